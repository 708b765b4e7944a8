"""Evaluate custom-uniform expression ASTs (from the manifest) into bool, int, float or tuple values.

Standalone on purpose: pure Python and :mod:`math`, no compiler import (the function vocabulary comes
from the contract, :mod:`enigma_pack.core.expressions`), no ``eval``. The AST node set
is documented in ``enigma_pack.parse.expr``; the compiler has already checked names, arities and
types, so a malformed AST is a bug and raises :class:`EvalError`.

Values: ``bool``, ``int`` (wrapped to signed 32 bits like Java and GLSL), ``float`` (Python doubles;
the GPU receives them as 32-bit floats), vectors as flat tuples, matrices as tuples of column tuples
(``m.0`` is column 0, as in GLSL and Iris's ``getColumn``). Arithmetic on vectors is componentwise,
with scalars broadcast.

Numerics never raise: every operation returns the IEEE-754 result a GPU (or Java) would produce —
``x / 0`` is ``±inf`` (``0 / 0`` is ``nan``), ``sqrt(-1)``, ``log(-1)``, ``asin(2)`` and
``sin(inf)`` are ``nan``, ``log(0)`` is ``-inf``, ``pow(0, -1)`` and ``inversesqrt(0)`` are ``inf``,
overflowing ``exp``/``pow`` give ``inf``. Integer ``%`` and ``fmod`` by zero give 0 (Java would throw,
GLSL leaves it undefined). Converting a float to ``int`` truncates and saturates like Java's cast
(``nan`` → 0, ``±inf`` → the int32 limits).

Semantics of the Iris functions where Iris leaves a choice:

* ``/`` always divides as floats (Iris has no integer division); ``%`` is Java's truncated remainder;
  ``fmod`` is the floored modulo (result has the divisor's sign).
* ``round(x)`` is ``floor(x + 0.5)``; ``sign``/``signum`` give -1, 0 or 1 (``nan`` stays ``nan``).
* ``if(c1, v1, [c2, v2, ...], else)`` evaluates only the chosen value; ``&&``/``||`` evaluate both
  sides (they are plain functions in Iris, which matters for ``smooth`` state).
* ``smooth([id,] value[, halfLifeUp[, halfLifeDown]])``: the first of 2–4 arguments is an id when it
  is a number literal (OptiFine's optional id; like Iris we accept and ignore it, every call keeps its
  own state, so two uniforms copy-pasted with the same id do not disturb each other). Exponential
  smoothing towards ``value`` by ``frameTime`` (from the environment, seconds) with the given
  half-lives in seconds (default 1; ``halfLifeDown`` defaults to ``halfLifeUp``); the first
  evaluation returns ``value``. State lives in :class:`EvalState`, keyed by the uniform's name and the
  call's position in its expression.
* ``random()`` is uniform in [0, 1), ``random(min, max)`` in [min, max); ``randomInt()`` is any int32,
  ``randomInt(n)`` in [0, n), ``randomInt(a, b)`` in [a, b) (an empty range gives its lower end).
  All draw from :class:`EvalState`'s seeded generator, so a run is reproducible.
"""

from __future__ import annotations

import math
import random as _random
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

from enigma_pack.core.expressions import FUNCTIONS

__all__ = ["EvalError", "EvalState", "FUNCTION_NAMES", "coerce", "evaluate", "evaluate_all"]

Value = object  # bool | int | float | tuple

_INT_MIN, _INT_MAX = -(2**31), 2**31 - 1
_INF = math.inf
_NAN = math.nan
_COMPONENTS = {name: i for i, names in enumerate(("0rxs", "1gyt", "2bzp", "3awq")) for name in names}


class EvalError(Exception):
    """A manifest expression that cannot be evaluated (unknown name or function, bad shape)."""


@dataclass(slots=True)
class EvalState:
    """State carried between evaluations (frames): ``smooth`` accumulators and the random generator.

    Attributes:
        seed: Seed of :attr:`rng`; the same seed gives the same ``random()`` sequence.
        smooth: Accumulated ``smooth(...)`` values by key.
        scope: Name of the uniform being evaluated (part of ``smooth`` keys); set by
            :func:`evaluate_all`.
        errors: Messages of uniforms :func:`evaluate_all` could not compute.
    """

    seed: int = 0
    smooth: dict = field(default_factory=dict)
    scope: str = ""
    errors: list = field(default_factory=list)
    rng: _random.Random = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.rng = _random.Random(self.seed)


# -- scalar helpers ------------------------------------------------------------------------------


def _wrap(value: int) -> int:
    return (value - _INT_MIN) % 2**32 + _INT_MIN


def _to_int(value) -> int:
    """Java's ``(int)`` cast: truncate towards zero, saturate, ``nan`` → 0."""
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int):
        return _wrap(value)
    if math.isnan(value):
        return 0
    if value >= _INT_MAX:
        return _INT_MAX
    if value <= _INT_MIN:
        return _INT_MIN
    return int(value)


def _is_int(value) -> bool:
    return isinstance(value, int)  # bools count as ints (0/1)


def _fdiv(a: float, b: float) -> float:
    try:
        return a / b
    except ZeroDivisionError:
        if a == 0 or math.isnan(a):
            return _NAN
        return math.copysign(_INF, a) * math.copysign(1.0, b)


def _java_rem(a: float, b: float) -> float:
    """Java's float ``%`` (C ``fmod``): sign of the dividend; ``x % 0`` and ``inf % y`` are ``nan``."""
    try:
        return math.fmod(a, b)
    except ValueError:
        return _NAN


def _int_rem(a: int, b: int) -> int:
    if b == 0:
        return 0
    r = abs(a) % abs(b)
    return _wrap(-r if a < 0 else r)


def _safe(fn: Callable[[float], float], domain_result: float = _NAN) -> Callable[[float], float]:
    """Wrap a :mod:`math` function so domain errors give ``nan`` and overflow gives ``inf``."""

    def wrapped(x: float) -> float:
        try:
            return fn(x)
        except OverflowError:
            return _INF
        except ValueError:
            return domain_result

    return wrapped


def _log_like(fn: Callable[[float], float]) -> Callable[[float], float]:
    def wrapped(x: float) -> float:
        if x == 0:
            return -_INF
        if x < 0 or math.isnan(x):
            return _NAN
        if x == _INF:
            return _INF
        return fn(x)

    return wrapped


def _pow(x: float, y: float) -> float:
    try:
        return math.pow(x, y)
    except OverflowError:
        odd = float(y).is_integer() and int(y) % 2 == 1
        return -_INF if x < 0 and odd else _INF
    except ValueError:
        if x == 0 and y < 0:
            odd = float(y).is_integer() and int(y) % 2 == 1
            return math.copysign(_INF, x) if odd else _INF
        return _NAN


def _exp_base(base: float) -> Callable[[float], float]:
    return lambda x: _pow(base, x)


def _sqrt(x: float) -> float:
    if math.isnan(x) or x < 0:
        return _NAN
    return math.sqrt(x)


def _inversesqrt(x: float) -> float:
    root = _sqrt(x)
    return _fdiv(1.0, root)


def _floor(x: float) -> float:
    return float(math.floor(x)) if math.isfinite(x) else x


def _ceil(x: float) -> float:
    return float(math.ceil(x)) if math.isfinite(x) else x


def _sign(x: float) -> float:
    if math.isnan(x):
        return x
    return 1.0 if x > 0 else -1.0 if x < 0 else 0.0


def _fmod(a, b):
    if _is_int(a) and _is_int(b):
        return 0 if b == 0 else _wrap(a % b)  # Python's % is already floored
    return _java_rem(_java_rem(a, b) + b, b)


def _has_nan(values) -> bool:
    return any(isinstance(x, float) and math.isnan(x) for x in values)


def _min(*values):
    # NaN propagates, as with Java's Math.min that Iris calls.
    return _NAN if _has_nan(values) else min(values)


def _max(*values):
    return _NAN if _has_nan(values) else max(values)


def _clamp(x, lo, hi):
    return _max(lo, _min(hi, x))


def _mix(a, b, t):
    return a + (b - a) * t


def _edge(edge, x):
    return 0.0 if x < edge else 1.0


def _abs(x):
    return _wrap(abs(x)) if _is_int(x) else abs(x)


def _atan(y, x=None):
    return math.atan(y) if x is None else math.atan2(y, x)


def _log(a, b=None):
    if b is None:
        return _log_like(math.log)(a)
    return _fdiv(_log_like(math.log)(b), _log_like(math.log)(a))


_trig = {
    "sin": _safe(math.sin),
    "cos": _safe(math.cos),
    "tan": _safe(math.tan),
    "asin": _safe(math.asin),
    "acos": _safe(math.acos),
}


# Componentwise functions: each takes and returns scalars; vectors are mapped over.
_FLOAT_FUNCTIONS: dict[str, Callable] = {
    **_trig,
    "atan": _atan,
    "atan2": math.atan2,
    "torad": math.radians,
    "radians": math.radians,
    "todeg": _safe(math.degrees),
    "degrees": _safe(math.degrees),
    "exp": _safe(math.exp),
    "exp2": _exp_base(2.0),
    "exp10": _exp_base(10.0),
    "log": _log,
    "log2": _log_like(math.log2),
    "log10": _log_like(math.log10),
    "pow": _pow,
    "sqrt": _sqrt,
    "inversesqrt": _inversesqrt,
    "sign": _sign,
    "signum": _sign,
    "frac": lambda x: x - _floor(x) if math.isfinite(x) else _NAN,
    "round": lambda x: _floor(x + 0.5),
    "floor": _floor,
    "ceil": _ceil,
    "mix": _mix,
    "edge": _edge,
}
# These keep ints as ints when every argument is an int.
_KEEP_FUNCTIONS: dict[str, Callable] = {
    "abs": _abs,
    "fmod": _fmod,
    "min": _min,
    "max": _max,
    "clamp": _clamp,
}

_CONSTRUCTORS = {f"{p}vec{n}": (p, n) for p in ("", "i", "b") for n in (2, 3, 4)}

#: Every function name of the expression language (the core table); :meth:`_Evaluator.call` implements
#: each one.
FUNCTION_NAMES = frozenset(FUNCTIONS)


# -- vector plumbing -----------------------------------------------------------------------------


def _float(value) -> float:
    return float(value)


def _componentwise(fn: Callable, args: list, keep_int: bool):
    sizes = {len(a) for a in args if isinstance(a, tuple)}
    if len(sizes) > 1:
        raise EvalError("vectors of different sizes are combined")

    def scalar(*xs):
        if keep_int and all(_is_int(x) for x in xs):
            return fn(*(int(x) for x in xs))
        return fn(*(_float(x) for x in xs))

    if not sizes:
        return scalar(*args)
    size = sizes.pop()
    columns = [a if isinstance(a, tuple) else (a,) * size for a in args]
    if any(isinstance(c, tuple) for col in columns for c in col):
        raise EvalError("matrices cannot be used in arithmetic")
    return tuple(scalar(*parts) for parts in zip(*columns))


def _arith(fn: str, a, b):
    if fn == "/":
        return _componentwise(_fdiv, [a, b], keep_int=False)
    int_op, float_op = _BINARY_NUMERIC[fn]
    return _componentwise(
        lambda x, y: _wrap(int_op(x, y)) if _is_int(x) and _is_int(y) else float_op(x, y),
        [a, b],
        keep_int=True,
    )


_BINARY_NUMERIC = {
    "+": (lambda x, y: x + y, lambda x, y: x + y),
    "-": (lambda x, y: x - y, lambda x, y: x - y),
    "*": (lambda x, y: x * y, lambda x, y: x * y),
    "%": (_int_rem, _java_rem),
}

_COMPARE = {
    "<": lambda x, y: x < y,
    ">": lambda x, y: x > y,
    "<=": lambda x, y: x <= y,
    ">=": lambda x, y: x >= y,
}


def _binary(fn: str, a, b):
    if fn in _BINARY_NUMERIC or fn == "/":
        return _arith(fn, a, b)
    if fn in _COMPARE:
        if isinstance(a, tuple) or isinstance(b, tuple):
            raise EvalError(f"`{fn}` needs scalars")
        return _COMPARE[fn](a, b)
    if fn in ("==", "!="):
        equal = a == b
        return equal if fn == "==" else not equal
    if fn == "&&":
        return _truth(a) and _truth(b)
    if fn == "||":
        return _truth(a) or _truth(b)
    raise EvalError(f"unknown operator `{fn}`")


def _truth(value) -> bool:
    if isinstance(value, tuple):
        raise EvalError("a vector is not a condition")
    return bool(value)


def _negate(value):
    if isinstance(value, tuple):
        return tuple(_negate(v) for v in value)
    if _is_int(value):
        return _wrap(-int(value))
    return -value


def _field(value, name: str):
    index = _COMPONENTS.get(name)
    if not isinstance(value, tuple) or index is None or index >= len(value):
        raise EvalError(f"no field `{name}` on {type(value).__name__}")
    return value[index]


def _construct(prefix: str, size: int, args: list):
    flat: list = []
    for a in args:
        flat.extend(a if isinstance(a, tuple) else (a,))
    if len(flat) == 1:
        flat *= size
    if len(flat) != size:
        raise EvalError(f"vec{size} needs {size} components, got {len(flat)}")
    convert = {"": _float, "i": _to_int, "b": bool}[prefix]
    return tuple(convert(x) for x in flat)


# -- the evaluator -------------------------------------------------------------------------------


class _Evaluator:
    def __init__(self, env: Mapping[str, object], state: EvalState):
        self.env = env
        self.state = state

    def eval(self, node: dict, path: tuple):
        try:
            op = node["op"]
        except (TypeError, KeyError):
            raise EvalError(f"not an expression node: {node!r}") from None
        if op in ("num", "int", "bool"):
            return node["value"]
        if op == "var":
            try:
                return self.env[node["name"]]
            except KeyError:
                raise EvalError(f"unknown name `{node['name']}`") from None
        if op == "field":
            return _field(self.eval(node["of"], path + (0,)), node["field"])
        if op == "neg":
            return _negate(self.eval(node["arg"], path + (0,)))
        if op == "not":
            return not _truth(self.eval(node["arg"], path + (0,)))
        if op == "bin":
            lhs = self.eval(node["lhs"], path + (0,))
            rhs = self.eval(node["rhs"], path + (1,))
            return _binary(node["fn"], lhs, rhs)
        if op == "call":
            return self.call(node, path)
        raise EvalError(f"unknown node `{op}`")

    def args(self, node: dict, path: tuple) -> list:
        return [self.eval(a, path + (i,)) for i, a in enumerate(node["args"])]

    def call(self, node: dict, path: tuple):
        fn = node["fn"]
        if fn == "if":
            return self.if_(node, path)
        if fn == "smooth":
            return self.smooth(node, path)
        args = self.args(node, path)
        if fn in _FLOAT_FUNCTIONS:
            return _componentwise(_FLOAT_FUNCTIONS[fn], args, keep_int=False)
        if fn in _KEEP_FUNCTIONS:
            return _componentwise(_KEEP_FUNCTIONS[fn], args, keep_int=True)
        if fn in _CONSTRUCTORS:
            return _construct(*_CONSTRUCTORS[fn], args)
        if fn == "between":
            x, lo, hi = args
            return lo <= x <= hi
        if fn == "equals":
            if len(args) == 2:
                return args[0] == args[1]
            a, b, epsilon = args
            return abs(a - b) <= epsilon
        if fn == "in":
            return any(args[0] == v for v in args[1:])
        if fn == "toInt":
            return _to_int(args[0])
        if fn == "toFloat":
            return float(args[0])
        if fn == "random":
            return self.random(args)
        if fn == "randomInt":
            return self.random_int(args)
        raise EvalError(f"unknown function `{fn}`")

    def if_(self, node: dict, path: tuple):
        args = node["args"]
        if len(args) < 3 or len(args) % 2 == 0:
            raise EvalError("`if` needs an odd number of arguments, at least 3")
        for i in range(0, len(args) - 1, 2):
            if _truth(self.eval(args[i], path + (i,))):
                return self.eval(args[i + 1], path + (i + 1,))
        return self.eval(args[-1], path + (len(args) - 1,))

    def smooth(self, node: dict, path: tuple):
        args = node["args"]
        if not 1 <= len(args) <= 4:
            raise EvalError("`smooth` takes 1 to 4 arguments")
        offset = 1 if len(args) >= 2 and args[0].get("op") in ("int", "num") else 0
        key = (self.state.scope, path)
        values = [float(self.eval(a, path + (i,))) for i, a in enumerate(args) if i >= offset]
        target = values[0]
        up = values[1] if len(values) > 1 else 1.0
        down = values[2] if len(values) > 2 else up
        previous = self.state.smooth.get(key)
        if previous is None or not math.isfinite(previous) or not math.isfinite(target):
            result = target
        else:
            half_life = up if target > previous else down
            dt = self.env.get("frameTime", 0.0)
            dt = float(dt) if isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0 else 0.0
            if not half_life > 0 or not math.isfinite(half_life):
                result = target
            else:
                keep = math.pow(2.0, -dt / half_life)
                result = target + (previous - target) * keep
        self.state.smooth[key] = result
        return result

    def random(self, args: list) -> float:
        rng = self.state.rng.random()
        if not args:
            return rng
        lo, hi = (float(a) for a in args)
        return lo + rng * (hi - lo)

    def random_int(self, args: list) -> int:
        rng = self.state.rng
        if not args:
            return rng.randint(_INT_MIN, _INT_MAX)
        lo, hi = (0, _to_int(args[0])) if len(args) == 1 else (_to_int(args[0]), _to_int(args[1]))
        return rng.randrange(lo, hi) if hi > lo else lo


def evaluate(ast: dict, env: Mapping[str, object], state: EvalState | None = None):
    """Evaluate one expression AST.

    Args:
        ast: A node as produced by ``enigma_pack.parse.expr.parse_expr``.
        env: Values of the names the expression reads (built-in uniforms, earlier custom ones).
        state: Carries ``smooth`` and ``random`` state across calls; None uses a fresh one.

    Returns:
        A bool, int, float or tuple.

    Raises:
        EvalError: The AST is malformed or reads a name missing from ``env``.

    Examples:
        >>> evaluate({"op": "bin", "fn": "/", "lhs": {"op": "int", "value": 1},
        ...           "rhs": {"op": "int", "value": 2}}, {})
        0.5
    """
    return _run(ast, env, state or EvalState())


def _run(ast: dict, env: Mapping[str, object], state: EvalState):
    try:
        return _Evaluator(env, state).eval(ast, ())
    except RecursionError:
        raise EvalError("expression nested too deeply") from None


def coerce(value, type_: str):
    """Convert an evaluated value to a declared custom-uniform type (``bool int float vecN``)."""
    if type_ == "bool":
        return _truth(value)
    if type_ == "int":
        if isinstance(value, tuple):
            raise EvalError("a vector is not an int")
        return _to_int(value)
    if type_ == "float":
        if isinstance(value, tuple):
            raise EvalError("a vector is not a float")
        return float(value)
    if type_ in ("vec2", "vec3", "vec4"):
        return _construct("", int(type_[3]), [value])
    raise EvalError(f"unknown type `{type_}`")


def _dependency_order(uniforms: Iterable[dict], errors: list) -> list[dict]:
    """Uniforms ordered so each comes after its ``depends`` (input order kept where free).

    Members of a dependency cycle (the compiler rejects those) and their users are left out, with a
    message in ``errors``.
    """
    by_name = {u["name"]: u for u in uniforms}
    placed: set[str] = set()
    failed: set[str] = set()
    visiting: set[str] = set()
    ordered: list[dict] = []

    def visit(name: str) -> bool:
        if name not in by_name or name in placed:
            return True  # not a custom uniform (an input from the environment), or already placed
        if name in failed:
            return False
        if name in visiting:
            errors.append(f"`{name}`: custom uniforms form a cycle")
            return False
        visiting.add(name)
        ok = all([visit(dep) for dep in by_name[name].get("depends", ())])
        visiting.discard(name)
        (placed if ok else failed).add(name)
        if ok:
            ordered.append(by_name[name])
        return ok

    for name in by_name:
        visit(name)
    return ordered


def evaluate_all(uniforms: list[dict], env: Mapping[str, object], state: EvalState | None = None) -> dict:
    """Evaluate a manifest's custom uniforms and variables in dependency order.

    Args:
        uniforms: Manifest records with ``name``, ``type``, ``depends`` and the AST under ``expr``
            (or ``ast``).
        env: Built-in uniform values for this frame.
        state: Frame-to-frame state; keep the same object across frames for ``smooth``.

    Returns:
        ``{name: value}`` for every uniform and variable that could be computed, converted to its
        declared type. Failures (a missing input, a cycle) are recorded in ``state.errors`` and leave
        the name (and its dependents) out.
    """
    state = state or EvalState()
    values: dict = {}
    scope = dict(env)
    for record in _dependency_order(uniforms, state.errors):
        name = record["name"]
        state.scope = name
        try:
            ast = record["expr"] if "expr" in record else record["ast"]
            value = coerce(_run(ast, scope, state), record["type"])
        except (EvalError, KeyError, TypeError, ValueError) as exc:
            state.errors.append(f"`{name}`: {exc}")
            continue
        values[name] = value
        scope[name] = value
    state.scope = ""
    return values
