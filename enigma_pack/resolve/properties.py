"""Interpret ``shaders.properties`` entries into typed settings, one handler per key family.

Syntax (Java properties, preprocessing) is the parse stage's job; this module gives keys meaning:
``blend.*``, ``flip.*``, ``texture.*``, ``program.*.enabled``, ``scale.*``, ``size.buffer.*``,
``alphaTest.*``, custom uniforms, feature flags and Iris's boolean switches.
Unknown keys get a warning with a did-you-mean.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from typing import Callable

from ..core.diagnostics import Diagnostics, Span
from ..core.vocabulary import BUFFER_ALIASES
from ..parse.ast import PropEntry

BLEND_FACTORS = (
    "ZERO ONE SRC_COLOR ONE_MINUS_SRC_COLOR DST_COLOR ONE_MINUS_DST_COLOR SRC_ALPHA "
    "ONE_MINUS_SRC_ALPHA DST_ALPHA ONE_MINUS_DST_ALPHA SRC_ALPHA_SATURATE"
).split()

BOOLEAN_KEYS = (
    "oldHandLight dynamicHandLight oldLighting shadowTerrain shadowTranslucent shadowEntities "
    "shadowBlockEntities shadowPlayer shadowLightBlockEntities underwaterOverlay vignette sun moon stars "
    "sky backFace.solid backFace.cutout backFace.cutoutMipped backFace.translucent rain.depth "
    "beacon.beam.depth allowConcurrentCompute separateAo voxelizeLightBlocks separateEntityDraws "
    "frustum.culling occlusion.culling shadow.enabled dhShadow.enabled skipAllRendering "
    "particles.before.deferred prepareBeforeShadow supportsColorCorrection"
).split()

ENUM_KEYS = {
    "clouds": ("off", "fast", "fancy"),
    "dhClouds": ("off", "on", "fancy"),
    "shadow.culling": ("false", "true", "reversed"),
}

#: Keys read from the original (un-preprocessed) file; accepted here without interpretation.
ORIGINAL_ONLY = ("iris.features.required", "iris.features.optional", "sliders", "screen")

FEATURE_FLAGS = (
    "SEPARATE_HARDWARE_SAMPLERS HIGHER_SHADOWCOLOR CUSTOM_IMAGES PER_BUFFER_BLENDING COMPUTE_SHADERS "
    "TESSELLATION_SHADERS TESSELATION_SHADERS ENTITY_TRANSLUCENT REVERSED_CULLING BLOCK_EMISSION_ATTRIBUTE SSBO"
).split()

#: The Iris feature flags enigma-pack implements end to end (compiler and runtime): per-buffer
#: blending, compute and tessellation programs, shadowcolor2-7, the emission in `at_midBlock.w` and
#: custom images (2D and 3D) and shader storage buffers. Separate hardware shadow samplers, entity
#: translucency and reversed culling are not implemented, so packs see them as absent, as on an
#: Iris without them.
SUPPORTED_FEATURES = frozenset(
    ("PER_BUFFER_BLENDING", "COMPUTE_SHADERS", "TESSELLATION_SHADERS", "TESSELATION_SHADERS", "HIGHER_SHADOWCOLOR",
     "BLOCK_EMISSION_ATTRIBUTE", "CUSTOM_IMAGES", "SSBO")
)


def feature_macros(entries, diags) -> tuple[dict[str, str], dict[str, str]]:
    """``iris.features.required``/``.optional`` of the original shaders.properties -> macros.

    Returns:
        ``(for shaders.properties, for GLSL and the other properties files)``: the first defines
        ``IRIS_FEATURE_<FLAG>`` for every flag enigma-pack supports; the second only for the pack's
        optional flags that it supports, spelled as the pack wrote them. A
        required flag it does not support gets EP248.
    """
    props = {f"IRIS_FEATURE_{f}": "1" for f in sorted(SUPPORTED_FEATURES)}
    glsl: dict[str, str] = {}
    for e in entries:
        if e.key not in ("iris.features.required", "iris.features.optional"):
            continue
        for flag in e.value.split():
            known = flag.upper() in FEATURE_FLAGS
            supported = flag.upper() in SUPPORTED_FEATURES
            if e.key.endswith("optional"):
                if supported:
                    glsl[f"IRIS_FEATURE_{flag}"] = "1"
            elif not supported:
                what = "is not an Iris feature flag" if not known else "is not implemented by enigma-pack's runtime"
                diags.emit("EP248", e.value_span, f"Required feature `{flag}` {what}",
                           help="Iris refuses a pack whose required feature it lacks; make it optional "
                                "(`iris.features.optional`) and test `IRIS_FEATURE_" + flag + "` in the shaders")
    return props, glsl


TEXTURE_STAGES = ("setup", "begin", "shadowcomp", "prepare", "gbuffers", "deferred", "composite")

ALPHA_FUNCS = ("NEVER", "LESS", "EQUAL", "LEQUAL", "GREATER", "NOTEQUAL", "GEQUAL", "ALWAYS")


def buffer_index(name: str) -> int | None:
    """``colortex7`` or a legacy alias → index 0..15; anything else → None.

    Examples:
        >>> buffer_index("colortex12"), buffer_index("gaux1"), buffer_index("colortex16")
        (12, 4, None)
    """
    if name in BUFFER_ALIASES:
        return BUFFER_ALIASES[name]
    m = re.fullmatch(r"colortex(\d{1,2})", name)
    if m and int(m.group(1)) < 16:
        return int(m.group(1))
    return None


@dataclass(frozen=True, slots=True)
class BlendMode:
    """``off`` (enabled False) or four factors ``src dst srcA dstA``."""

    enabled: bool
    src: str = "ONE"
    dst: str = "ZERO"
    src_alpha: str = "ONE"
    dst_alpha: str = "ZERO"

    def to_json(self) -> dict | str:
        if not self.enabled:
            return "off"
        return {"src": self.src, "dst": self.dst, "src_alpha": self.src_alpha, "dst_alpha": self.dst_alpha}


@dataclass(frozen=True, slots=True)
class TextureBinding:
    stage: str  # texture stage (gbuffers, deferred, …) or "*" for customTexture
    name: str  # sampler name (or custom image slot number as text)
    value: str  # path or resource location or raw form
    span: Span


@dataclass
class ShaderProperties:
    booleans: dict[str, bool] = field(default_factory=dict)
    enums: dict[str, str] = field(default_factory=dict)
    blend: dict[str, BlendMode] = field(default_factory=dict)
    blend_spans: dict[str, Span] = field(default_factory=dict)
    buffer_blend: dict[str, dict[int, BlendMode]] = field(default_factory=dict)
    buffer_blend_spans: dict[tuple[str, int], Span] = field(default_factory=dict)
    flips: dict[str, dict[int, bool]] = field(default_factory=dict)
    enabled: dict[str, tuple[str, Span]] = field(default_factory=dict)
    scale: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    buffer_size: dict[int, tuple[str, str]] = field(default_factory=dict)
    alpha_test: dict[str, tuple[str, float] | None] = field(default_factory=dict)
    #: (``alphaTest`` | ``scale`` | ``flip``, program) → the key of its first entry (for diagnostics).
    key_spans: dict[tuple[str, str], Span] = field(default_factory=dict)
    textures: list[TextureBinding] = field(default_factory=list)
    noise_texture: TextureBinding | None = None
    custom_uniform_entries: list[PropEntry] = field(default_factory=list)
    particles_ordering: str | None = None
    indirect: dict[str, tuple[int, int]] = field(default_factory=dict)
    images: dict[str, PropEntry] = field(default_factory=dict)  # image.<name> entries, planned in plan.py
    buffer_objects: dict[int, PropEntry] = field(default_factory=dict)  # planned in plan.plan_buffers
    mipmap_filters: dict[int, str] = field(default_factory=dict)

    def to_json(self) -> dict:
        return {
            "booleans": dict(sorted(self.booleans.items())),
            "enums": dict(sorted(self.enums.items())),
            "scale": {k: list(v) for k, v in sorted(self.scale.items())},
            "buffer_size": {f"colortex{k}": list(v) for k, v in sorted(self.buffer_size.items())},
            "alpha_test": {
                k: (None if v is None else {"func": v[0], "ref": v[1]}) for k, v in sorted(self.alpha_test.items())
            },
            "particles_ordering": self.particles_ordering,
            "indirect": {k: list(v) for k, v in sorted(self.indirect.items())},
        }


def _vspan(e: PropEntry) -> Span:
    return e.value_span


def parse_blend(value: str, span: Span, diags: Diagnostics) -> BlendMode | None:
    v = value.strip()
    if v == "off":
        return BlendMode(False)
    parts = v.split(" ")
    if "" in parts:
        diags.emit(
            "EP242",
            span,
            "Blend factors are separated by more than one space",
            help="Use single spaces: Iris splits on one space and rejects the doubled ones",
        )
        parts = [p for p in parts if p]
    if len(parts) != 4:
        diags.emit(
            "EP241",
            span,
            f"Blend mode needs 4 factors `src dst srcAlpha dstAlpha` or `off`, got {len(parts)}",
            help="Write e.g. `SRC_ALPHA ONE_MINUS_SRC_ALPHA ONE ONE_MINUS_SRC_ALPHA`",
        )
        return None
    ok = True
    col = 0
    for p in parts:
        col = v.find(p, col)
        if p not in BLEND_FACTORS:
            near = difflib.get_close_matches(p.upper(), BLEND_FACTORS, n=1)
            diags.emit(
                "EP241",
                Span(span.path, span.line, span.column + col, span.line, span.column + col + len(p)),
                f"Unknown blend factor `{p}`",
                help=f"Did you mean `{near[0]}`?" if near else "Use one of " + ", ".join(BLEND_FACTORS),
            )
            ok = False
        col += len(p)
    if not ok:
        return None
    return BlendMode(True, *parts)


class _Registry:
    def __init__(self) -> None:
        self.exact: dict[str, Callable] = {}
        self.prefix: list[tuple[str, Callable]] = []

    def on(self, key: str, prefix: bool = False):
        def deco(fn):
            if prefix:
                self.prefix.append((key, fn))
            else:
                self.exact[key] = fn
            return fn

        return deco

    def find(self, key: str):
        if key in self.exact:
            return self.exact[key], ""
        for p, fn in sorted(self.prefix, key=lambda t: -len(t[0])):
            if key.startswith(p):
                return fn, key[len(p):]
        return None, None

    def known_keys(self) -> list[str]:
        return list(self.exact) + [p + "…" for p, _ in self.prefix]


REG = _Registry()


def _bool(e: PropEntry, diags: Diagnostics) -> bool | None:
    v = e.value.strip()
    if v in ("true", "1"):
        return True
    if v in ("false", "0"):
        return False
    diags.emit("EP243", _vspan(e), f"`{e.key}` takes `true` or `false`, not `{v}`")
    return None


for _k in BOOLEAN_KEYS:

    def _h(props: ShaderProperties, e: PropEntry, rest: str, diags: Diagnostics, _k=_k) -> None:
        b = _bool(e, diags)
        if b is not None:
            props.booleans[_k] = b

    REG.exact[_k] = _h

for _k, _choices in ENUM_KEYS.items():

    def _h(props, e, rest, diags, _k=_k, _choices=_choices):
        v = e.value.strip()
        if v not in _choices:
            diags.emit("EP243", _vspan(e), f"`{_k}` takes one of " + ", ".join(f"`{c}`" for c in _choices) + f", not `{v}`")
            return
        props.enums[_k] = v

    REG.exact[_k] = _h

for _k in ORIGINAL_ONLY:
    REG.exact[_k] = lambda props, e, rest, diags: None


@REG.on("profile.", prefix=True)
@REG.on("screen.", prefix=True)
@REG.on("version.", prefix=True)
def _ignored(props, e, rest, diags):
    return None


@REG.on("particles.ordering", prefix=True)
def _particles(props, e, rest, diags):
    v = e.value.strip().upper()
    if v not in ("BEFORE", "MIXED", "AFTER"):
        diags.emit("EP243", _vspan(e), f"`{e.key}` takes `BEFORE`, `MIXED` or `AFTER`, not `{e.value.strip()}`")
        return
    props.particles_ordering = v


@REG.on("blend.", prefix=True)
def _blend(props, e, rest, diags):
    if "." in rest:
        program, buf = rest.split(".", 1)
        idx = buffer_index(buf)
        if idx is None:
            diags.emit(
                "EP244",
                e.key_span,
                f"Unknown buffer `{buf}` in `{e.key}`",
                help="Use `colortex0` … `colortex15` or a legacy alias (`gcolor`, `gaux1`, …)",
            )
            return
        mode = parse_blend(e.value, _vspan(e), diags)
        if mode is not None:
            props.buffer_blend.setdefault(program, {})[idx] = mode
            props.buffer_blend_spans[(program, idx)] = e.key_span
        return
    mode = parse_blend(e.value, _vspan(e), diags)
    if mode is not None:
        props.blend[rest] = mode
        props.blend_spans[rest] = e.key_span


@REG.on("flip.", prefix=True)
def _flip(props, e, rest, diags):
    if "." not in rest:
        diags.emit("EP245", e.key_span, f"`{e.key}` needs a program and a buffer: `flip.<program>.<buffer>`")
        return
    program, buf = rest.split(".", 1)
    idx = buffer_index(buf)
    if idx is None:
        diags.emit("EP244", e.key_span, f"Unknown buffer `{buf}` in `{e.key}`", help="Use `colortex0` … `colortex15`")
        return
    b = _bool(e, diags)
    if b is not None:
        props.flips.setdefault(program, {})[idx] = b
        props.key_spans.setdefault(("flip", program), e.key_span)


@REG.on("program.", prefix=True)
def _program(props, e, rest, diags):
    if not rest.endswith(".enabled"):
        diags.emit("EP240", e.key_span, f"Unknown key `{e.key}`", help="Only `program.<name>.enabled` exists")
        return
    props.enabled[rest[: -len(".enabled")]] = (e.value, _vspan(e))


@REG.on("scale.", prefix=True)
def _scale(props, e, rest, diags):
    props.key_spans.setdefault(("scale", rest), e.key_span)
    parts = e.value.split()
    try:
        nums = [float(p) for p in parts]
    except ValueError:
        diags.emit("EP243", _vspan(e), f"`{e.key}` takes `scale [offsetX offsetY]` as numbers")
        return
    if len(nums) == 1:
        props.scale[rest] = (nums[0], 0.0, 0.0)
    elif len(nums) == 3:
        props.scale[rest] = (nums[0], nums[1], nums[2])
    else:
        diags.emit("EP243", _vspan(e), f"`{e.key}` takes 1 or 3 numbers, got {len(nums)}")


@REG.on("size.buffer.", prefix=True)
def _size(props, e, rest, diags):
    idx = buffer_index(rest)
    if idx is None:
        diags.emit("EP244", e.key_span, f"Unknown buffer `{rest}` in `{e.key}`", help="Use `colortex0` … `colortex15`")
        return
    parts = e.value.split()
    if len(parts) != 2 or not all(re.fullmatch(r"\d+(\.\d*)?|\.\d+", p) for p in parts):
        diags.emit("EP243", _vspan(e), f"`{e.key}` takes `W H`: integers (pixels) or decimals (screen fraction)")
        return
    props.buffer_size[idx] = (parts[0], parts[1])


@REG.on("alphaTest.", prefix=True)
def _alpha(props, e, rest, diags):
    props.key_spans.setdefault(("alphaTest", rest), e.key_span)
    v = e.value.split()
    if v and v[0] in ("off", "false"):
        props.alpha_test[rest] = None
        return
    if len(v) < 2:
        diags.emit("EP243", _vspan(e), f"`{e.key}` takes `off` or `FUNC REF`")
        return
    func = v[0][3:] if v[0].startswith("GL_") else v[0]
    if func not in ALPHA_FUNCS:
        near = difflib.get_close_matches(func, ALPHA_FUNCS, n=1)
        diags.emit("EP243", _vspan(e), f"Unknown alpha function `{v[0]}`", help=f"Did you mean `{near[0]}`?" if near else None)
        return
    try:
        ref = float(v[1])
    except ValueError:
        diags.emit("EP243", _vspan(e), f"Alpha reference `{v[1]}` is not a number")
        return
    props.alpha_test[rest] = (func, ref)


@REG.on("texture.noise")
def _noise(props, e, rest, diags):
    props.noise_texture = TextureBinding("*", "noisetex", e.value.strip(), _vspan(e))


@REG.on("texture.", prefix=True)
def _texture(props, e, rest, diags):
    if "." not in rest:
        diags.emit("EP245", e.key_span, f"`{e.key}` needs a stage and a name: `texture.<stage>.<name>`")
        return
    stage, name = rest.split(".", 1)
    if stage not in TEXTURE_STAGES:
        near = difflib.get_close_matches(stage, TEXTURE_STAGES, n=1)
        diags.emit(
            "EP246",
            e.key_span,
            f"Unknown texture stage `{stage}`",
            help=f"Did you mean `{near[0]}`?" if near else "Use one of " + ", ".join(TEXTURE_STAGES),
        )
        return
    # OptiFine's `.0`–`.9` de-duplication suffix: the sampler name ends at the first dot.
    name = name.split(".", 1)[0]
    props.textures.append(TextureBinding(stage, name, e.value.strip(), _vspan(e)))


@REG.on("customTexture.", prefix=True)
def _custom_texture(props, e, rest, diags):
    props.textures.append(TextureBinding("*", rest, e.value.strip(), _vspan(e)))


@REG.on("uniform.", prefix=True)
@REG.on("variable.", prefix=True)
def _uniform(props, e, rest, diags):
    props.custom_uniform_entries.append(e)


@REG.on("indirect.", prefix=True)
def _indirect(props, e, rest, diags):
    parts = e.value.split()
    if len(parts) != 2 or not all(p.lstrip("-").isdigit() for p in parts):
        diags.emit("EP243", _vspan(e), f"`{e.key}` takes `<bufferIndex> <offset>`")
        return
    props.indirect[rest] = (int(parts[0]), int(parts[1]))


@REG.on("image.", prefix=True)
def _image(props, e, rest, diags):
    props.images[rest] = e


@REG.on("bufferObject.", prefix=True)
def _buffer_object(props, e, rest, diags):
    if not rest.isdigit() or int(rest) > 8:
        diags.emit("EP243", e.key_span, f"`{e.key}`: buffer object index must be 0 … 8")
        return
    props.buffer_objects[int(rest)] = e


MIPMAP_FILTERS = ("box", "alpha", "srgb", "alpha_srgb")


@REG.on("mipmap.", prefix=True)
def _mipmap_filter(props, e, rest, diags):
    """Enigma extension (the seed's four mipmap filters): ``mipmap.colortexN = box|alpha|srgb|alpha_srgb``."""
    idx = buffer_index(rest)
    if idx is None:
        diags.emit("EP244", e.key_span, f"Unknown buffer `{rest}` in `{e.key}`", help="Use `colortex0` … `colortex15`")
        return
    v = e.value.strip()
    if v not in MIPMAP_FILTERS:
        near = difflib.get_close_matches(v, MIPMAP_FILTERS, n=1)
        diags.emit(
            "EP243",
            _vspan(e),
            f"Unknown mipmap filter `{v}`",
            help=f"Did you mean `{near[0]}`?" if near else "Use one of " + ", ".join(f"`{f}`" for f in MIPMAP_FILTERS),
        )
        return
    props.mipmap_filters[idx] = v


@REG.on("dimension.", prefix=True)
def _dimension(props, e, rest, diags):
    diags.emit(
        "EP240",
        e.key_span,
        f"`{e.key}` in `shaders.properties` is not read",
        help="Map dimensions to folders in `dimension.properties`",
        severity=None,
    )


def interpret_properties(entries: list[PropEntry], diags: Diagnostics) -> ShaderProperties:
    """Typed settings from the preprocessed entries; later duplicates win (Java properties semantics)."""
    props = ShaderProperties()
    last: dict[str, PropEntry] = {}
    order: list[str] = []
    for e in entries:
        if e.key not in last:
            order.append(e.key)
        last[e.key] = e
    known = REG.known_keys()
    for key in order:
        e = last[key]
        handler, rest = REG.find(key)
        if handler is None:
            plain = [k.rstrip("…") for k in known]
            near = difflib.get_close_matches(key, plain, n=1, cutoff=0.7)
            diags.emit(
                "EP240",
                e.key_span,
                f"Unknown key `{key}` in `shaders.properties`",
                help=f"Did you mean `{near[0]}`?" if near else None,
            )
            continue
        handler(props, e, rest, diags)
    return props
