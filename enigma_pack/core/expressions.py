"""The function vocabulary of the custom-uniform expression language: names, arities and result rules.

One table both sides read: the compiler (``enigma_pack.resolve.custom_uniforms``) checks every call
against :data:`FUNCTIONS` and derives its result type from :attr:`Signature.result`; the runtime
(``enigma_runtime.expr``) implements every name of it. Plain data and stdlib only.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Callable


class Result(enum.Enum):
    """How a function's result type follows from its argument types."""

    FLOAT_MAP = "float_map"  # componentwise over scalars/vectors of one size; float elements
    KEEP_MAP = "keep_map"  # componentwise; int elements when every argument is int or bool, else float
    FLOAT = "float"  # scalar arguments, a float
    INT = "int"  # scalar arguments, an int
    BOOL = "bool"  # scalar arguments, a bool
    SELECT = "select"  # `if`: scalar conditions; the common type of the values
    CONSTRUCT = "construct"  # a vector constructor: the vector type the function is named after


#: Vector types by name: (element type, component count).
VECTOR_TYPES: dict[str, tuple[str, int]] = {
    f"{p}vec{n}": (e, n) for p, e in (("", "float"), ("i", "int"), ("b", "bool")) for n in (2, 3, 4)
}


@dataclass(frozen=True, slots=True)
class Signature:
    """How a function is called: its argument counts and the rule for its result type.

    Attributes:
        min_args: The fewest arguments accepted.
        max_args: The most arguments accepted, None for no bound.
        result: How the result type follows from the argument types.
        arity_text: How to describe the accepted counts when ``min_args``/``max_args`` do not say it.
        valid_count: The accepted counts, when they are not the whole range.
    """

    min_args: int
    max_args: int | None
    result: Result
    arity_text: str = ""
    valid_count: Callable[[int], bool] | None = field(default=None)

    def accepts(self, count: int) -> bool:
        if self.valid_count is not None:
            return self.valid_count(count)
        return count >= self.min_args and (self.max_args is None or count <= self.max_args)

    def describe(self) -> str:
        if self.arity_text:
            return self.arity_text
        if self.max_args == self.min_args:
            return f"{self.min_args} argument" + ("" if self.min_args == 1 else "s")
        if self.max_args is None:
            return f"at least {self.min_args} arguments"
        return f"{self.min_args} to {self.max_args} arguments"


_FLOAT1 = Signature(1, 1, Result.FLOAT_MAP)

#: Every function of the expression language with its signature.
FUNCTIONS: dict[str, Signature] = {
    **{name: _FLOAT1 for name in (
        "sin", "cos", "tan", "asin", "acos", "torad", "todeg", "radians", "degrees",
        "exp", "exp2", "exp10", "log2", "log10", "sqrt", "inversesqrt",
        "sign", "signum", "frac", "round", "floor", "ceil",
    )},
    "atan": Signature(1, 2, Result.FLOAT_MAP),
    "log": Signature(1, 2, Result.FLOAT_MAP),  # log(x) or Iris's log(base, x)
    "atan2": Signature(2, 2, Result.FLOAT_MAP),
    "pow": Signature(2, 2, Result.FLOAT_MAP),
    "edge": Signature(2, 2, Result.FLOAT_MAP),  # Iris's step(edge, x)
    "abs": Signature(1, 1, Result.KEEP_MAP),
    "fmod": Signature(2, 2, Result.KEEP_MAP),
    "min": Signature(2, 16, Result.KEEP_MAP),
    "max": Signature(2, 16, Result.KEEP_MAP),
    "clamp": Signature(3, 3, Result.KEEP_MAP),
    "mix": Signature(3, 3, Result.FLOAT_MAP),
    "smooth": Signature(1, 4, Result.FLOAT),
    "if": Signature(3, 33, Result.SELECT, "an odd number of arguments, at least 3",
                    lambda n: n >= 3 and n % 2 == 1),
    "between": Signature(3, 3, Result.BOOL),
    "equals": Signature(2, 3, Result.BOOL),
    "in": Signature(2, 32, Result.BOOL),
    "random": Signature(0, 2, Result.FLOAT, "no arguments or 2 (min, max)", lambda n: n in (0, 2)),
    "randomInt": Signature(0, 2, Result.INT),
    "toInt": Signature(1, 1, Result.INT),
    "toFloat": Signature(1, 1, Result.FLOAT),
    **{name: Signature(1, n, Result.CONSTRUCT) for name, (_, n) in VECTOR_TYPES.items()},
}

__all__ = ["FUNCTIONS", "VECTOR_TYPES", "Result", "Signature"]
