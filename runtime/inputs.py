"""Turn a rendered pipeline into what each program reads that the preview does not model.

A program's active inputs are its uniforms, samplers and vertex attributes after preparation (what
the driver kept). For each program, :func:`unmodelled_inputs` lists those the runtime supplies only
as a stand-in, so an author sees where the preview and the game may differ:

* a uniform the runtime never writes (it reads 0), or writes as a fixed placeholder
  (:data:`enigma_runtime.uniforms.FIXED_UNIFORMS`: a player, held items, thunder, biomes...), or
  declares with a type the runtime's value does not convert to (it stays 0);
* a sampler the binder (:mod:`enigma_runtime.binding`) feeds from a 1×1 dummy texture, or the flat
  ``normals``/``specular`` defaults (the built-in atlas has no PBR maps);
* a vertex attribute outside the runtime's vertex record (:data:`enigma_runtime.vertices.VERTEX_DTYPE`).

The values compared against are those of the last frame rendered (``Pipeline.frame``) with each
pass's overlay (:func:`enigma_runtime.uniforms.pass_uniforms`), so custom uniforms count as modelled.
Nothing here draws or changes what a frame renders.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from .uniforms import FIXED_UNIFORMS, is_image, is_sampler, pack_value, pass_uniforms
from .vertices import VERTEX_DTYPE

__all__ = ["InputKind", "ProgramInputs", "Supply", "Unmodelled", "glsl_type_name", "unmodelled_inputs"]

# Pass kinds whose program the pipeline runs.
_PROGRAM_PASSES = ("geometry", "fullscreen", "compute")
# Generated textures (Resources.aux_texture names) that stand in for what nothing feeds.
_DUMMIES = ("dummy2d", "dummy3d", "dummy_shadow", "dummy_int", "dummy_uint", "black")
_FLAT = ("normals", "specular")

_GLSL_TYPES = {
    0x1404: "int", 0x1405: "uint", 0x1406: "float", 0x140A: "double",
    0x8B50: "vec2", 0x8B51: "vec3", 0x8B52: "vec4", 0x8B53: "ivec2", 0x8B54: "ivec3", 0x8B55: "ivec4",
    0x8B56: "bool", 0x8B57: "bvec2", 0x8B58: "bvec3", 0x8B59: "bvec4",
    0x8B5A: "mat2", 0x8B5B: "mat3", 0x8B5C: "mat4", 0x8DC6: "uvec2", 0x8DC7: "uvec3", 0x8DC8: "uvec4",
    0x8B5D: "sampler1D", 0x8B5E: "sampler2D", 0x8B5F: "sampler3D", 0x8B60: "samplerCube",
    0x8B61: "sampler1DShadow", 0x8B62: "sampler2DShadow", 0x8B63: "sampler2DRect",
    0x8DC0: "sampler1DArray", 0x8DC1: "sampler2DArray", 0x8DC4: "sampler2DArrayShadow",
    0x8DC5: "samplerCubeShadow", 0x8DCA: "isampler2D", 0x8DCB: "isampler3D", 0x8DD2: "usampler2D",
    0x8DD3: "usampler3D", 0x9108: "sampler2DMS",
}


class InputKind(Enum):
    """What a program input is."""

    UNIFORM = "uniform"
    SAMPLER = "sampler"
    ATTRIBUTE = "attribute"


class Supply(Enum):
    """How the runtime stands in for an input it does not model; the value says it in words."""

    UNSET = "never set: reads 0"
    FIXED = "fixed placeholder"
    MISTYPED = "declared with a type the runtime's value does not fit: reads 0"
    DUMMY = "dummy texture"
    FLAT = "flat default (no PBR maps)"
    UNFED = "not in the vertex record: reads (0, 0, 0, 1)"


@dataclass(frozen=True, slots=True)
class Unmodelled:
    """One input of a program that the preview supplies only as a stand-in.

    Attributes:
        name: The name the program declares.
        kind: Uniform, sampler or attribute.
        type: Its GLSL type (``float``, ``sampler2D``; the GL enum in hex when unknown).
        supply: What the runtime gives it instead.
        value: The fixed value, for :attr:`Supply.FIXED`; empty otherwise.
    """

    name: str
    kind: InputKind
    type: str
    supply: Supply
    value: str = ""


@dataclass(frozen=True, slots=True)
class ProgramInputs:
    """The unmodelled inputs of one program.

    Attributes:
        program: The manifest program key.
        passes: Ids of the passes that run it, in frame order.
        inputs: Its unmodelled inputs, sorted by kind then name.
    """

    program: str
    passes: tuple[str, ...]
    inputs: tuple[Unmodelled, ...]


def glsl_type_name(gl_type: int | None) -> str:
    """The GLSL name of a GL type enum (``0x1406`` -> ``float``), else the enum in hex.

    Examples:
        >>> glsl_type_name(0x8B5E), glsl_type_name(0x9999)
        ('sampler2D', '0x9999')
    """
    if gl_type is None:
        return "?"
    return _GLSL_TYPES.get(int(gl_type), f"0x{int(gl_type):04X}")


def _texture_supply(resources, texture) -> Supply | None:
    """DUMMY or FLAT when ``texture`` is one of the generated stand-ins, else None."""
    if tuple(getattr(texture, "size", ())) not in ((1, 1), (1, 1, 1)):
        return None  # every stand-in is a single texel: anything larger is real data
    for names, supply in ((_DUMMIES, Supply.DUMMY), (_FLAT, Supply.FLAT)):
        if any(texture is resources.aux_texture(n) for n in names):
            return supply
    return None


def _fixed_text(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple):
        return "(" + ", ".join(_fixed_text(v) for v in value) + ")"
    return repr(value)


def _pass_inputs(pipe, cp, index: int, spec: dict, values: dict, custom: set[str]) -> list[Unmodelled]:
    program = cp.program
    found: list[Unmodelled] = []
    for name in program:
        member = program[name]
        kind = type(member).__name__
        type_name = glsl_type_name(getattr(member, "gl_type", None))
        if kind == "Attribute":
            if not name.startswith("gl_") and name not in VERTEX_DTYPE.names:
                found.append(Unmodelled(name, InputKind.ATTRIBUTE, type_name, Supply.UNFED))
            continue
        if kind != "Uniform" or is_image(member):
            continue
        if is_sampler(member):
            texture = pipe.resources.image_samplers.get(name) or pipe.binder.sampler_texture(
                index, name, member.gl_type, spec, cp, {})
            supply = _texture_supply(pipe.resources, texture)
            if supply is not None:
                found.append(Unmodelled(name, InputKind.SAMPLER, type_name, supply))
            continue
        if getattr(member, "array_length", 1) != 1 or name not in values:
            found.append(Unmodelled(name, InputKind.UNIFORM, type_name, Supply.UNSET))
        elif pack_value(values[name], member.fmt) is None:
            found.append(Unmodelled(name, InputKind.UNIFORM, type_name, Supply.MISTYPED))
        elif name in FIXED_UNIFORMS and name not in custom:
            found.append(Unmodelled(name, InputKind.UNIFORM, type_name, Supply.FIXED, _fixed_text(values[name])))
    return found


def unmodelled_inputs(pipe) -> list[ProgramInputs]:
    """Per program the pipeline runs, the inputs it declares that the runtime does not model.

    Args:
        pipe: A :class:`~enigma_runtime.pipeline.Pipeline` that has rendered at least one frame.

    Returns:
        One entry per program with anything to report, sorted by program key; programs whose every
        input is modelled are left out. An input counts once per program: a sampler is listed when
        a stand-in feeds it in any of the program's passes.

    Raises:
        ValueError: No frame has been rendered yet.
    """
    frame = pipe.frame
    if frame is None:
        raise ValueError("unmodelled_inputs needs a rendered frame")
    uses: dict[str, list[tuple[int, dict]]] = {}
    for index, spec in enumerate(pipe.passes):
        key = spec.get("program", "")
        if spec.get("kind") in _PROGRAM_PASSES and key in pipe.programs:
            uses.setdefault(key, []).append((index, spec))
    # A pack's custom uniform of a placeholder's name replaces the placeholder: that one is modelled.
    custom = {str(r.get("name")) for r in pipe.manifest.get("custom_uniforms") or [] if r.get("kind") == "uniform"}
    out = []
    order = list(InputKind)
    for key in sorted(uses):
        cp = pipe.programs[key]
        seen: dict[tuple[InputKind, str], Unmodelled] = {}
        for index, spec in uses[key]:
            values = dict(frame.values)
            values.update(pass_uniforms(frame, spec)[0])
            for item in _pass_inputs(pipe, cp, index, spec, values, custom):
                seen.setdefault((item.kind, item.name), item)
        if seen:
            inputs = tuple(sorted(seen.values(), key=lambda u: (order.index(u.kind), u.name)))
            out.append(ProgramInputs(key, tuple(str(s.get("id", key)) for _, s in uses[key]), inputs))
    return out
