"""Resolve `uniform.*`/`variable.*` properties entries into type-checked custom uniforms, in dependency order.

Iris semantics (``CustomUniforms.java``): the key is ``uniform.<type>.<name>``
(uploaded to programs) or ``variable.<type>.<name>`` (internal, only usable by other expressions);
``<type>`` is one of ``bool float int vec2 vec3 vec4``. A later definition of an already defined name
is ignored; a name that shadows a built-in uniform, an unknown name, an unknown function or a type
error makes the definition "broken", and everything that uses a broken definition is dropped too.
What survives is returned topologically sorted (ties in declaration order).

Static typing follows Iris's overloads where they are unambiguous: ``int op int`` stays ``int`` except
``/`` (Iris has no integer division, so ``1 / 2`` is ``0.5``); scalars ``bool``/``int``/``float``
convert into one another implicitly (Iris's own tests assign ``1 && 0`` to a ``bool`` and
``if(1, 1, 0)`` to a ``bool``); vectors combine componentwise with vectors of the same size and, as in
GLSL, with scalars. A result must fit the declared type: a scalar for a scalar, a vector of the
declared size for ``vecN``.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Callable, Sequence

import networkx as nx

from ..core.diagnostics import Diagnostics, Span
from ..core.expressions import FUNCTIONS, VECTOR_TYPES, Result, Signature
from ..parse.ast import PropEntry
from ..parse.expr import ParsedExpr, parse_expr_located

__all__ = [
    "CUSTOM_TYPES",
    "FUNCTIONS",
    "IRIS_UNIFORMS",
    "CustomUniform",
    "resolve_custom_uniforms",
]

#: Every uniform Iris provides to custom uniform expressions and shaders,
#: with its GLSL type.
IRIS_UNIFORMS: dict[str, str] = {
    # §9.1 matrices
    "gbufferModelView": "mat4",
    "gbufferModelViewInverse": "mat4",
    "gbufferPreviousModelView": "mat4",
    "gbufferProjection": "mat4",
    "gbufferProjectionInverse": "mat4",
    "gbufferPreviousProjection": "mat4",
    "shadowModelView": "mat4",
    "shadowModelViewInverse": "mat4",
    "shadowProjection": "mat4",
    "shadowProjectionInverse": "mat4",
    "dhProjection": "mat4",
    "dhProjectionInverse": "mat4",
    "dhPreviousProjection": "mat4",
    "modelViewMatrix": "mat4",
    "modelViewMatrixInverse": "mat4",
    "projectionMatrix": "mat4",
    "projectionMatrixInverse": "mat4",
    "textureMatrix": "mat4",
    "normalMatrix": "mat3",
    "chunkOffset": "vec3",
    "alphaTestRef": "float",
    # §9.2 camera
    "near": "float",
    "far": "float",
    "cameraPosition": "vec3",
    "eyeAltitude": "float",
    "previousCameraPosition": "vec3",
    "cameraPositionInt": "ivec3",
    "cameraPositionFract": "vec3",
    "previousCameraPositionInt": "ivec3",
    "previousCameraPositionFract": "vec3",
    "eyePosition": "vec3",
    "relativeEyePosition": "vec3",
    "playerLookVector": "vec3",
    "playerBodyVector": "vec3",
    "firstPersonCamera": "bool",
    # §9.3 time
    "worldTime": "int",
    "worldDay": "int",
    "moonPhase": "int",
    "frameCounter": "int",
    "frameTime": "float",
    "frameTimeCounter": "float",
    "currentDate": "ivec3",
    "currentTime": "ivec3",
    "currentYearTime": "ivec2",
    "cloudTime": "float",
    # §9.4 world, weather, biome, fog
    "rainStrength": "float",
    "wetness": "float",
    "thunderStrength": "float",
    "skyColor": "vec3",
    "fogColor": "vec3",
    "fogMode": "int",
    "fogShape": "int",
    "fogDensity": "float",
    "fogStart": "float",
    "fogEnd": "float",
    "biome": "int",
    "biome_category": "int",
    "biome_precipitation": "int",
    "rainfall": "float",
    "temperature": "float",
    "bedrockLevel": "int",
    "heightLimit": "int",
    "logicalHeightLimit": "int",
    "cloudHeight": "float",
    "hasCeiling": "bool",
    "hasSkylight": "bool",
    "ambientLight": "float",
    "lightningBoltPosition": "vec4",
    "dhFarPlane": "float",
    "dhNearPlane": "float",
    "dhRenderDistance": "int",
    # §9.5 celestial
    "sunAngle": "float",
    "shadowAngle": "float",
    "sunPosition": "vec3",
    "moonPosition": "vec3",
    "shadowLightPosition": "vec3",
    "upPosition": "vec3",
    # §9.6 viewport
    "viewWidth": "float",
    "viewHeight": "float",
    "aspectRatio": "float",
    "atlasSize": "ivec2",
    "gtextureSize": "ivec2",
    "iris_ScreenSize": "vec2",
    # §9.6 eye and player state
    "isEyeInWater": "int",
    "eyeBrightness": "ivec2",
    "eyeBrightnessSmooth": "ivec2",
    "blindness": "float",
    "darknessFactor": "float",
    "darknessLightFactor": "float",
    # The End's sky flashes (Iris for Minecraft 1.21.9+); 0 elsewhere.
    "endFlashIntensity": "float",
    "previousEndFlashIntensity": "float",
    "endFlashPosition": "vec3",
    "nightVision": "float",
    "screenBrightness": "float",
    "playerMood": "float",
    "constantMood": "float",
    "hideGUI": "bool",
    "isRightHanded": "bool",
    "is_sneaking": "bool",
    "is_sprinting": "bool",
    "is_hurt": "bool",
    "is_invisible": "bool",
    "is_burning": "bool",
    "is_on_ground": "bool",
    "isSpectator": "bool",
    "currentPlayerHealth": "float",
    "currentPlayerHunger": "float",
    "currentPlayerArmor": "float",
    "currentPlayerAir": "float",
    "maxPlayerHealth": "float",
    "maxPlayerHunger": "float",
    "maxPlayerArmor": "float",
    "maxPlayerAir": "float",
    "pi": "float",
    # §9.6 rendering state and ID maps
    "entityColor": "vec4",
    "entityId": "int",
    "blockEntityId": "int",
    "currentRenderedItemId": "int",
    "renderStage": "int",
    "blendFunc": "ivec4",
    "heldItemId": "int",
    "heldItemId2": "int",
    "heldBlockLightValue": "int",
    "heldBlockLightValue2": "int",
    "heldBlockLightColor": "vec3",
    "heldBlockLightColor2": "vec3",
    "currentSelectedBlockId": "int",
    "currentSelectedBlockPos": "vec3",
    "currentColorSpace": "int",
    "centerDepthSmooth": "float",
}

#: The types a custom uniform or variable may declare.
CUSTOM_TYPES = ("bool", "float", "int", "vec2", "vec3", "vec4")

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SCALARS = ("bool", "int", "float")  # in promotion order
_MATRICES = {"mat3": 3, "mat4": 4}
# Component names by index, as Iris registers its accessors.
_COMPONENTS = {name: i for i, names in enumerate(("0rxs", "1gyt", "2bzp", "3awq")) for name in names}


@dataclass(frozen=True, slots=True)
class CustomUniform:
    """One accepted ``uniform.*``/``variable.*`` definition.

    Attributes:
        kind: ``"uniform"`` (uploaded) or ``"variable"`` (internal).
        type: The declared type, one of :data:`CUSTOM_TYPES`.
        name: The GLSL name.
        ast: The expression AST (see ``enigma_pack.parse.expr``).
        depends: Custom uniforms/variables the expression reads, sorted.
        span: The key of the definition.
        uses: Built-in Iris uniforms the expression reads, sorted.
    """

    kind: str
    type: str
    name: str
    ast: dict
    depends: tuple[str, ...]
    span: Span
    uses: tuple[str, ...] = ()

    def to_json(self) -> dict:
        """The manifest form, the input of ``enigma_runtime.expr.evaluate_all``."""
        return {
            "kind": self.kind,
            "type": self.type,
            "name": self.name,
            "expr": self.ast,
            "depends": list(self.depends),
            "uses": list(self.uses),
            "span": self.span.to_json(),
        }


# -- types -------------------------------------------------------------------------------------


class _Mismatch(Exception):
    """Internal: a type error, carrying its message."""


def _shape(t: str) -> tuple[str, int]:
    """(element type, size) of a scalar or vector type; matrices are rejected."""
    if t in _SCALARS:
        return t, 1
    if t in VECTOR_TYPES:
        return VECTOR_TYPES[t]
    raise _Mismatch(f"a `{t}` cannot be used here")


def _vec_of(element: str, size: int) -> str:
    if size == 1:
        return element
    return {"float": "vec", "int": "ivec", "bool": "bvec"}[element] + str(size)


def _common_size(types: Sequence[str]) -> int:
    sizes = {_shape(t)[1] for t in types} - {1}
    if len(sizes) > 1:
        shown = ", ".join(f"`{t}`" for t in types)
        raise _Mismatch(f"vectors of different sizes are combined ({shown})")
    return sizes.pop() if sizes else 1


def _numeric_element(types: Sequence[str]) -> str:
    return "int" if all(_shape(t)[0] in ("int", "bool") for t in types) else "float"


def _float_map(args: Sequence[str]) -> str:
    return _vec_of("float", _common_size(args))


def _keep_map(args: Sequence[str]) -> str:
    return _vec_of(_numeric_element(args), _common_size(args))


def _scalars_to(result: str) -> Callable[[Sequence[str]], str]:
    def rule(args: Sequence[str]) -> str:
        for t in args:
            if _shape(t)[1] != 1:
                raise _Mismatch(f"a scalar is needed, got `{t}`")
        return result

    return rule


def _unify(types: Sequence[str]) -> str:
    """The type all ``types`` convert to (``if`` branches)."""
    shapes = [_shape(t) for t in types]
    sizes = {n for _, n in shapes}
    if len(sizes) > 1:
        raise _Mismatch("the branches have different types (" + ", ".join(f"`{t}`" for t in types) + ")")
    element = max((e for e, _ in shapes), key=_SCALARS.index)
    return _vec_of(element, sizes.pop())


def _if_rule(args: Sequence[str]) -> str:
    conditions, values = args[0:-1:2], [*args[1:-1:2], args[-1]]
    for t in conditions:
        if _shape(t)[1] != 1:
            raise _Mismatch(f"a condition must be a scalar, got `{t}`")
    return _unify(values)


def _construct(element: str, size: int, args: Sequence[str]) -> str:
    components = [_shape(t)[1] for t in args]
    if components != [1] and sum(components) != size:
        raise _Mismatch(f"`{_vec_of(element, size)}` needs {size} components, got {sum(components)}")
    return _vec_of(element, size)


#: The result-type rule of each kind of function (:class:`~enigma_pack.core.expressions.Result`).
_RULES: dict[Result, Callable[[Sequence[str]], str]] = {
    Result.FLOAT_MAP: _float_map,
    Result.KEEP_MAP: _keep_map,
    Result.FLOAT: _scalars_to("float"),
    Result.INT: _scalars_to("int"),
    Result.BOOL: _scalars_to("bool"),
    Result.SELECT: _if_rule,
}


def _result_type(fn: str, signature: Signature, args: Sequence[str]) -> str:
    """The type a call of ``fn`` with arguments of types ``args`` returns (raises ``_Mismatch``)."""
    if signature.result is Result.CONSTRUCT:
        return _construct(*VECTOR_TYPES[fn], args)
    return _RULES[signature.result](args)


def _field_type(t: str, name: str) -> str:
    index = _COMPONENTS.get(name)
    if t in _MATRICES:
        size = _MATRICES[t]
        if index is None or index >= size:
            raise _Mismatch(f"`{t}` has columns `0` to `{size - 1}`, not `{name}`")
        return f"vec{size}"
    if t in VECTOR_TYPES:
        element, size = VECTOR_TYPES[t]
        if index is None or index >= size:
            valid = " ".join("xyzw"[:size])
            raise _Mismatch(f"`{t}` has no component `{name}` (it has `{valid}`)")
        return element
    raise _Mismatch(f"a `{t}` has no fields")


_ARITHMETIC = {"+", "-", "*"}
_ORDERING = {"<", ">", "<=", ">="}


def _binary_type(fn: str, lhs: str, rhs: str) -> str:
    if lhs in _MATRICES or rhs in _MATRICES:
        raise _Mismatch(f"`{fn}` cannot take a matrix; select a column with `.0`–`.3`")
    if fn in _ARITHMETIC or fn == "%":
        return _keep_map([lhs, rhs])
    if fn == "/":
        return _float_map([lhs, rhs])
    if fn in ("==", "!="):
        if _shape(lhs)[1] != _shape(rhs)[1]:
            raise _Mismatch(f"`{fn}` compares `{lhs}` with `{rhs}`")
        return "bool"
    # ordering and logic operators need scalars
    for t in (lhs, rhs):
        if _shape(t)[1] != 1:
            raise _Mismatch(f"`{fn}` needs scalars, got `{t}`")
    return "bool"


def _assignable(result: str, declared: str) -> bool:
    if declared in _SCALARS:
        return result in _SCALARS
    size = VECTOR_TYPES[declared][1]
    return result in (f"vec{size}", f"ivec{size}")


# -- checking one expression ---------------------------------------------------------------------


def _did_you_mean(name: str, candidates) -> str | None:
    close = difflib.get_close_matches(name, list(candidates), n=1)
    return f"Did you mean `{close[0]}`?" if close else None


class _Checker:
    """Walks one AST: records names it reads and reports unknown names, bad calls and type errors."""

    def __init__(
        self,
        parsed: ParsedExpr,
        fallback: Span,
        types: dict[str, str],
        unparsed: set[str],
        diags: Diagnostics,
    ):
        self.parsed = parsed
        self.unparsed = unparsed
        self.fallback = fallback
        self.types = types
        self.diags = diags
        self.depends: set[str] = set()
        self.uses: set[str] = set()
        self.failed = False

    def _error(self, code: str, node: dict, message: str, help_: str | None = None) -> None:
        self.failed = True
        self.diags.emit(code, self.parsed.span_of(node, self.fallback), message, help=help_)

    def check(self, node: dict) -> str | None:
        """The static type of ``node``, or None when it has an error (already reported)."""
        handler = getattr(self, "_" + node["op"])
        return handler(node)

    def _num(self, node: dict) -> str:
        return "float"

    def _int(self, node: dict) -> str:
        return "int"

    def _bool(self, node: dict) -> str:
        return "bool"

    def _var(self, node: dict) -> str | None:
        name = node["name"]
        if name in self.types:
            self.depends.add(name)
            return self.types[name]
        if name in IRIS_UNIFORMS:
            self.uses.add(name)
            return IRIS_UNIFORMS[name]
        if name in self.unparsed:
            # Iris never defines a name whose expression does not parse; its users fail with it.
            self.failed = True
            self.diags.emit(
                "EP162", self.parsed.span_of(node, self.fallback),
                f"Uses `{name}`, whose definition does not parse; this definition is dropped",
            )
            return None
        if name in FUNCTIONS:
            self._error("EP154", node, f"`{name}` is a function, not a value", f"Call it as `{name}(...)`")
            return None
        self._error(
            "EP154", node, f"Unknown name `{name}`",
            _did_you_mean(name, [*IRIS_UNIFORMS, *self.types]),
        )
        return None

    def _field(self, node: dict) -> str | None:
        of = self.check(node["of"])
        if of is None:
            return None
        try:
            return _field_type(of, node["field"])
        except _Mismatch as exc:
            self._error("EP159", node, f"Unknown field `.{node['field']}`: {exc}")
            return None

    def _neg(self, node: dict) -> str | None:
        arg = self.check(node["arg"])
        if arg is None:
            return None
        try:
            return _keep_map([arg])
        except _Mismatch as exc:
            self._error("EP158", node, f"Cannot negate: {exc}")
            return None

    def _not(self, node: dict) -> str | None:
        arg = self.check(node["arg"])
        if arg is None:
            return None
        if arg not in _SCALARS:
            self._error("EP158", node, f"`!` needs a scalar, got `{arg}`")
            return None
        return "bool"

    def _bin(self, node: dict) -> str | None:
        lhs, rhs = self.check(node["lhs"]), self.check(node["rhs"])
        if lhs is None or rhs is None:
            return None
        try:
            return _binary_type(node["fn"], lhs, rhs)
        except _Mismatch as exc:
            self._error("EP158", node, f"Type mismatch in `{node['fn']}`: {exc}")
            return None

    def _call(self, node: dict) -> str | None:
        fn, args = node["fn"], node["args"]
        arg_types = [self.check(a) for a in args]
        signature = FUNCTIONS.get(fn)
        if signature is None:
            self._error("EP152", node, f"Unknown function `{fn}`", _did_you_mean(fn, FUNCTIONS))
            return None
        if not signature.accepts(len(args)):
            self._error(
                "EP153", node,
                f"`{fn}` takes {signature.describe()}, got {len(args)}",
            )
            return None
        if any(t is None for t in arg_types):
            return None
        try:
            return _result_type(fn, signature, arg_types)  # type: ignore[arg-type]
        except _Mismatch as exc:
            self._error("EP158", node, f"Type mismatch in `{fn}(...)`: {exc}")
            return None


# -- resolving the set ---------------------------------------------------------------------------


@dataclass(slots=True)
class _Definition:
    kind: str
    type: str
    name: str
    entry: PropEntry
    index: int
    parsed: ParsedExpr
    depends: tuple[str, ...] = ()
    uses: tuple[str, ...] = ()


def _split_key(entry: PropEntry, diags: Diagnostics) -> tuple[str, str, str] | None:
    kind, _, rest = entry.key.partition(".")
    type_, dot, name = rest.partition(".")
    if not dot or not name:
        diags.emit(
            "EP160", entry.key_span, f"`{entry.key}` has no name",
            help=f"Write the key as `{kind}.<type>.<name>`",
        )
        return None
    if type_ not in CUSTOM_TYPES:
        diags.emit(
            "EP155", entry.key_span, f"Unknown {kind} type `{type_}`; the line is ignored",
            help=_did_you_mean(type_, CUSTOM_TYPES) or "Use one of `bool float int vec2 vec3 vec4`",
        )
        return None
    if not _IDENT.fullmatch(name):
        diags.emit(
            "EP160", entry.key_span, f"`{name}` is not a valid {kind} name",
            help="Use letters, digits and `_`, starting with a letter",
        )
        return None
    return kind, type_, name


def resolve_custom_uniforms(entries: Sequence[PropEntry], diags: Diagnostics) -> list[CustomUniform]:
    """Check every ``uniform.*``/``variable.*`` entry and order the survivors by dependency.

    Args:
        entries: Properties entries in file order (other keys are ignored).
        diags: Receives EP150–EP162 diagnostics.

    Returns:
        The accepted definitions, each after everything it depends on.
    """
    definitions: dict[str, _Definition] = {}
    unparsed: set[str] = set()
    for entry in entries:
        if not entry.key.startswith(("uniform.", "variable.")):
            continue
        split = _split_key(entry, diags)
        if split is None:
            continue
        kind, type_, name = split
        if name in IRIS_UNIFORMS:
            # Iris refuses a custom uniform that shadows a built-in one and keeps loading the pack
            # (Complementary v4 has `uniform.float.rainStrength = clamp(rainStrength, 0.0, 1.0)`):
            # the definition is dropped, and every use of the name reads the built-in value.
            diags.emit(
                "EP161", entry.key_span,
                f"`{name}` is a built-in uniform; this custom {kind} is ignored and the built-in value is used",
                help="Rename the custom uniform and use the new name in the shaders",
            )
            continue
        if name in definitions:
            first = definitions[name].entry.key_span
            diags.emit(
                "EP156", entry.key_span, f"`{name}` is already defined; this definition is ignored",
                notes=[f"first defined at {first}"],
            )
            continue
        parsed = parse_expr_located(entry.value, entry.value_span, diags)
        if parsed is None:
            unparsed.add(name)
            continue
        definitions[name] = _Definition(kind, type_, name, entry, len(definitions), parsed)

    types = {d.name: d.type for d in definitions.values()}
    broken: set[str] = set()
    for d in definitions.values():
        checker = _Checker(d.parsed, d.entry.value_span, types, unparsed, diags)
        result = checker.check(d.parsed.ast)
        d.depends, d.uses = tuple(sorted(checker.depends)), tuple(sorted(checker.uses))
        if checker.failed:
            broken.add(d.name)
        elif result is not None and not _assignable(result, d.type):
            diags.emit(
                "EP158", d.entry.value_span,
                f"`{d.name}` is declared `{d.type}` but its expression is `{result}`",
                help=f"Change the declared type or make the expression a `{d.type}`",
            )
            broken.add(d.name)

    graph = nx.DiGraph()
    graph.add_nodes_from(definitions)
    for d in definitions.values():
        graph.add_edges_from((dep, d.name) for dep in d.depends)

    order = {name: d.index for name, d in definitions.items()}
    in_cycle: set[str] = set()
    components = [c for c in nx.strongly_connected_components(graph)
                  if len(c) > 1 or graph.has_edge(next(iter(c)), next(iter(c)))]
    for component in sorted(components, key=lambda c: min(order[n] for n in c)):
        first = min(component, key=order.__getitem__)
        path = [first] + [v for _, v in nx.find_cycle(graph.subgraph(component), source=first)]
        others = sorted(component - {first}, key=order.__getitem__)
        diags.emit(
            "EP157", definitions[first].entry.key_span,
            "Custom uniforms form a cycle " + " -> ".join(f"`{n}`" for n in path),
            notes=[f"`{n}` is defined at {definitions[n].entry.key_span}" for n in others],
            help="Break the cycle so that each value is computed from earlier ones",
        )
        in_cycle |= component
    broken |= in_cycle

    acyclic = graph.subgraph(set(graph) - in_cycle)
    for name in nx.lexicographical_topological_sort(acyclic, key=order.__getitem__):
        if name in broken:
            continue
        d = definitions[name]
        bad = [dep for dep in d.depends if dep in broken]
        if bad:
            diags.emit(
                "EP162", d.entry.key_span,
                f"`{name}` is dropped because `{bad[0]}` has errors",
                notes=[f"`{bad[0]}` is defined at {definitions[bad[0]].entry.key_span}"],
            )
            broken.add(name)

    ok = graph.subgraph(set(graph) - broken)
    return [
        CustomUniform(
            d.kind, d.type, d.name, d.parsed.ast, d.depends, d.entry.key_span, d.uses,
        )
        for d in (definitions[n] for n in nx.lexicographical_topological_sort(ok, key=order.__getitem__))
    ]
