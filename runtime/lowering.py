"""Turn an eligible fullscreen fragment program into compute GLSL that stores its draw buffers with imageStore.

A fullscreen pass draws one triangle over its targets, so its fragment shader runs once per pixel
with nothing from the rasterizer but the pixel position and interpolated screen coordinates. When
the program also uses no derivatives, no ``discard`` and no blending, the same body can run as a
compute dispatch of one invocation per pixel (on an H100 a 1080p RGBA16F pass took
0.45 ms as fragment and 0.03 ms as compute; llvmpipe runs both alike).

:func:`lower_fragment` rewrites the fragment text in place, line for line, so the driver's line
numbers still map through the stage's source map:

* ``#version`` becomes 430 (or stays, when higher);
* ``void main()`` is renamed ``enigma_fragmentMain``; a new ``main`` appended after the last line
  sets the inputs, calls it and stores every output;
* outputs (``layout(location = N) out vecK name;``) and inputs (``in vec2 uv;``) lose their
  qualifier and become plain globals; ``gl_FragCoord`` becomes the invocation's pixel centre;
* an input the vertex shader assigns from ``vaUV0`` (or ``vaPosition.xy``) becomes
  ``(vec2(gl_GlobalInvocationID.xy) + 0.5) / vec2(size)``.

It returns None whenever equivalence is not certain: the checks are conservative token scans, and
anything they do not recognise keeps the fragment path. :class:`FullscreenLowering` applies it to
a :class:`enigma_runtime.pipeline.Pipeline` (``fullscreen="compute"``, or ``"auto"`` on NVIDIA).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import moderngl

from .binding import target_for
from .formats import layout_for
from .glsl_text import code_view, implicit_lod_on, split_directives, squash
from .mipmaps import ImageFormat, image_format
from .passes import apply_uniforms, attachments, framebuffer
from .programs import CompiledProgram, read_stage
from .uniforms import UniformWriter, pass_uniforms

__all__ = [
    "FULLSCREEN_MODES",
    "LOCAL_SIZE",
    "FullscreenLowering",
    "Lowering",
    "LoweringEntry",
    "explain_lowering",
    "lower_fragment",
    "passthrough_varyings",
    "resolve_mode",
]

#: Values of ``Pipeline.from_manifest(..., fullscreen=...)`` and ``render --fullscreen``.
FULLSCREEN_MODES = ("auto", "fragment", "compute")

#: Work-group size of lowered programs (x, y).
LOCAL_SIZE = (8, 8)

#: Uniform holding the dispatch size in pixels (the draw buffers' size).
SIZE_UNIFORM = "enigma_LoweredSize"
#: Image uniform of draw buffer ``N``.
OUTPUT_IMAGE = "enigma_LoweredOut{}"
_ENTRY = "enigma_fragmentMain"
_PIXEL = "enigma_LoweredPixel"
_FRAG_COORD = "vec4(vec2(gl_GlobalInvocationID.xy) + 0.5, 0.5, 1.0)"

# Built-ins and functions whose meaning needs the rasterizer (or that only a fragment shader has).
_FRAGMENT_ONLY = frozenset({
    "discard", "gl_FragData", "gl_FragDepth", "gl_FragColor", "gl_FrontFacing", "gl_PointCoord",
    "gl_SampleID", "gl_SamplePosition", "gl_SampleMaskIn", "gl_SampleMask", "gl_PrimitiveID",
    "gl_Layer", "gl_ViewportIndex", "gl_ClipDistance", "gl_CullDistance", "gl_HelperInvocation",
    "dFdx", "dFdy", "fwidth", "dFdxFine", "dFdyFine", "dFdxCoarse", "dFdyCoarse", "fwidthFine",
    "fwidthCoarse", "interpolateAtCentroid", "interpolateAtSample", "interpolateAtOffset",
    "textureQueryLod",
})
_IDENT = re.compile(r"[A-Za-z_]\w*")
_FLOAT_TYPES = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4}
_INT_TYPES = {"int": 1, "ivec2": 2, "ivec3": 3, "ivec4": 4}
_UINT_TYPES = {"uint": 1, "uvec2": 2, "uvec3": 3, "uvec4": 4}
_OUT_DECL = re.compile(
    r"^(?:layout\s*\(\s*location\s*=\s*(?P<loc>\d+)\s*\)\s*)?out\s+(?:(?:highp|mediump|lowp)\s+)?"
    r"(?P<type>float|vec[234]|int|ivec[234]|uint|uvec[234])\s+(?P<name>[A-Za-z_]\w*)\s*$"
)
_IN_DECL = re.compile(
    r"^(?:(?:smooth|noperspective|centroid)\s+)*in\s+(?:(?:highp|mediump|lowp)\s+)?"
    r"(?P<type>float|vec[234])\s+(?P<name>[A-Za-z_]\w*)\s*$"
)
_VERTEX_OUT = re.compile(
    r"^(?:(?:smooth|noperspective|centroid)\s+)*out\s+(?:(?:highp|mediump|lowp)\s+)?"
    r"(?P<type>vec[23])\s+(?P<name>[A-Za-z_]\w*)\s*$"
)
_VERSION = re.compile(r"^[ \t]*#[ \t]*version[ \t]+(\d+)([ \t]+\w+)?[ \t]*$", re.MULTILINE)
_OUT_COLOR_NAME = re.compile(r"^outColor(\d+)$")

# Right-hand sides a pass-through vertex shader may assign (whitespace removed): screen
# coordinates in 0..1, which is what `vaUV0` and `vaPosition.xy` hold for the fullscreen triangle.
_UV_SOURCES = {"vaUV0": "vec2", "vaUV0.xy": "vec2", "vaUV0.st": "vec2", "vaPosition.xy": "vec2",
               "gl_MultiTexCoord0.xy": "vec2", "gl_MultiTexCoord0.st": "vec2", "gl_Vertex.xy": "vec2",
               "vaPosition": "vec3", "vaPosition.xyz": "vec3"}
_NUM = r"(?:{v}(?:\.0*)?|{v}?\.0+)"
_ONE, _TWO, _ZERO = _NUM.format(v="1"), _NUM.format(v="2"), _NUM.format(v="0")
_POSITION_FORMS = (
    re.compile(rf"^vec4\(\(?(?:vaPosition|gl_Vertex)\.xy\*{_TWO}-{_ONE}\)?,{_ZERO},{_ONE}\)$"),
    re.compile(rf"^vec4\({_TWO}\*(?:vaPosition|gl_Vertex)\.xy-{_ONE},{_ZERO},{_ONE}\)$"),
    # The fullscreen matrices map 0..1 onto clip space with z = 0 (uniforms.pass_uniforms).
    re.compile(rf"^projectionMatrix\*\(?modelViewMatrix\*vec4\(vaPosition,{_ONE}\)\)?$"),
)


@dataclass(frozen=True, slots=True)
class Lowering:
    """The result of lowering one fullscreen program.

    Attributes:
        source: The compute GLSL, or None when the program cannot be lowered safely.
        reason: Why not (a sentence fragment), when ``source`` is None.
        outputs: Per draw-buffer slot, the image uniform the compute program stores to, or None
            for a slot it does not write.
        formats: Per draw-buffer slot, the image format of that uniform (None where not written).
    """

    source: str | None
    reason: str | None = None
    outputs: tuple[str | None, ...] = ()
    formats: tuple[ImageFormat | None, ...] = ()


def _refuse(reason: str) -> Lowering:
    return Lowering(None, reason)


@dataclass(slots=True)
class _Head:
    """A top-level declaration or function header: text from the previous boundary to ``;`` or ``{``."""

    start: int
    end: int
    text: str
    terminator: str
    words: set[str] = field(default_factory=set)  # identifiers outside parentheses


_STRUCTURE = re.compile(r"[(){};]|[A-Za-z_]\w*")
_BRACES = re.compile(r"[{}]")


def _top_level(body: str) -> list[_Head] | None:
    """Top-level heads of comment- and directive-free code; None when braces do not balance.

    Jumps from token to token (parentheses, braces, ``;``, identifiers at the top level) and from
    brace to brace inside bodies: a loop over characters cost ~0.1 s a program on a large pack.
    """
    heads: list[_Head] = []
    depth = paren = 0
    start = 0
    words: set[str] = set()
    i = 0
    structure, braces = _STRUCTURE.search, _BRACES.search
    while True:
        if depth == 0:
            m = structure(body, i)
            if m is None:
                break
            tok = m.group()
            i = m.end()
            if tok == "(":
                paren += 1
            elif tok == ")":
                paren -= 1
            elif paren == 0 and (tok == ";" or tok == "{"):
                heads.append(_Head(start, m.start(), body[start:m.start()], tok, words))
                words = set()
                if tok == "{":
                    depth = 1
                start = i
            elif paren == 0 and tok != "}":
                words.add(tok)
        else:
            m = braces(body, i)
            if m is None:
                break
            i = m.end()
            if m.group() == "{":
                depth += 1
            else:
                depth -= 1
                if depth == 0:
                    start = i
    if depth != 0 or paren != 0:
        return None
    return heads


def _function_body(body: str, name: str) -> tuple[int, int] | None:
    """(start, end) of the body of ``void name()`` (inside its braces), or None."""
    m = re.search(rf"\b(?:void|vec4)\s+{name}\s*\(\s*(?:void\s*)?\)\s*\{{", body)
    if m is None:
        return None
    depth, i = 1, m.end()
    while i < len(body) and depth:
        if body[i] == "{":
            depth += 1
        elif body[i] == "}":
            depth -= 1
        i += 1
    return (m.end(), i - 1) if depth == 0 else None


def passthrough_varyings(vertex_text: str) -> dict[str, str] | None:
    """The outputs of a plain fullscreen pass-through vertex shader, or None if it is anything else.

    Accepted: a ``main`` made only of ``gl_Position = <fullscreen position>;`` and
    ``name = vaUV0;`` (or ``vaUV0.xy``, ``vaPosition.xy``, ``vaPosition``, their compatibility
    spellings), where every declared output is assigned exactly once. The position must be
    ``vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0)``, ``projectionMatrix * modelViewMatrix *
    vec4(vaPosition, 1.0)``, or a call of a function without parameters returning one of them.

    Returns:
        Output name -> GLSL type (``vec2`` or ``vec3``).

    Examples:
        >>> passthrough_varyings('''#version 330 core
        ... in vec3 vaPosition; in vec2 vaUV0; out vec2 uv;
        ... void main() { uv = vaUV0; gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0); }''')
        {'uv': 'vec2'}
        >>> passthrough_varyings('''#version 330 core
        ... in vec3 vaPosition; in vec2 vaUV0; out vec2 uv;
        ... void main() { uv = vaUV0 * 0.5; gl_Position = vec4(vaPosition.xy, 0.0, 1.0); }''') is None
        True
    """
    code = code_view(vertex_text)
    body, directives = split_directives(code)
    heads = _top_level(body)
    if heads is None:
        return None
    declared: dict[str, str] = {}
    for head in heads:
        if "out" not in head.words:
            continue
        m = _VERTEX_OUT.match(head.text.strip())
        if m is None or head.terminator != ";":
            return None
        declared[m["name"]] = m["type"]
    main = _function_body(body, "main")
    if main is None or "{" in body[main[0]:main[1]]:
        return None
    statements = [s.strip() for s in body[main[0]:main[1]].split(";")]
    if statements and statements[-1] == "":
        statements.pop()
    assigned: dict[str, str] = {}
    position = 0
    used = {"gl_Position", "vaPosition", "vaUV0", "gl_Vertex", "gl_MultiTexCoord0", *declared}
    for statement in statements:
        lhs, eq, rhs = statement.partition("=")
        lhs, rhs = lhs.strip(), squash(rhs)
        if not eq or rhs.startswith("="):
            return None
        if lhs == "gl_Position":
            if not _fullscreen_position(rhs, body):
                return None
            position += 1
            used.update(_IDENT.findall(rhs))
        elif lhs in declared and lhs not in assigned and _UV_SOURCES.get(rhs) == declared[lhs]:
            assigned[lhs] = declared[lhs]
        else:
            return None
    if position != 1 or set(assigned) != set(declared):
        return None
    # A macro could give any of these names another meaning.
    defined = set(re.findall(r"#\s*define\s+([A-Za-z_]\w*)", directives))
    if defined & used:
        return None
    return assigned


def _fullscreen_position(rhs: str, body: str) -> bool:
    if any(form.match(rhs) for form in _POSITION_FORMS):
        return True
    m = re.fullmatch(r"([A-Za-z_]\w*)\(\)", rhs)
    if m is None or m.group(1) == "main":
        return False
    span = _function_body(body, m.group(1))
    if span is None:
        return False
    inner = squash(body[span[0]:span[1]])
    ret = re.fullmatch(r"return(.+);", inner)
    return ret is not None and any(form.match(ret.group(1)) for form in _POSITION_FORMS)


def _attachment_formats(attachments) -> list[ImageFormat | None | str]:
    """Per slot: the image format, None (slot not written), or ``"bad:<name>"`` (cannot be stored)."""
    out: list = []
    for a in attachments:
        if a is None:
            out.append(None)
            continue
        fmt = image_format(a)
        name = getattr(a, "requested", None) or getattr(a, "name", a)
        out.append(fmt if fmt is not None else f"bad:{name}")
    return out


def _store_value(kind: str, type_name: str, name: str) -> str:
    count = {**_FLOAT_TYPES, **_INT_TYPES, **_UINT_TYPES}[type_name]
    vec, zero, one = {"float": ("vec4", "0.0", "1.0"), "int": ("ivec4", "0", "1"),
                      "uint": ("uvec4", "0u", "1u")}[kind]
    pad = {1: [zero, zero, one], 2: [zero, one], 3: [one], 4: []}[count]
    return f"{vec}({', '.join([name, *pad])})" if pad else name


def _type_kind(type_name: str) -> str:
    if type_name in _INT_TYPES:
        return "int"
    if type_name in _UINT_TYPES:
        return "uint"
    return "float"


def explain_lowering(fragment_text: str, vertex_text: str, attachments, *, mipmapped=(),
                     lods=None) -> Lowering:
    """Lower a fullscreen program and say why when it cannot be.

    Args:
        fragment_text: The fragment stage as compiled (flattened, ``prepare_source`` applied).
        vertex_text: The vertex stage, which must be a plain pass-through (:func:`passthrough_varyings`).
        attachments: Per draw-buffer slot (fragment output location), the texture written: a
            :class:`enigma_runtime.formats.TextureLayout`, a manifest format name, or None for a
            slot whose writes are dropped.
        mipmapped: Sampler names whose textures may have mip levels while the pass runs; sampling
            them with an implicit level of detail is refused (a compute shader reads level 0),
            except as ``texture(S, uv)`` on a pass-through screen coordinate when ``lods`` gives
            the level the fragment version derives for ``S``: that call becomes ``textureLod``.
        lods: Sampler name -> level of detail of a screen-coordinate lookup in this pass,
            ``log2(max(texture size / pass size))``.

    Returns:
        A :class:`Lowering`: the compute source and the image uniform per slot, or the reason.
    """
    code = code_view(fragment_text)
    body, _directives = split_directives(code)
    tokens = set(_IDENT.findall(code))
    bad = sorted(tokens & _FRAGMENT_ONLY)
    if bad:
        return _refuse(f"uses `{bad[0]}`")
    if any(t.startswith("enigma_Lowered") or t == _ENTRY for t in tokens):
        return _refuse("already uses the names the lowering adds")
    version = _VERSION.search(code)
    if version is None:
        return _refuse("has no `#version` line")
    varyings = passthrough_varyings(vertex_text)
    if varyings is None:
        return _refuse("its vertex shader is not a plain fullscreen pass-through")
    heads = _top_level(body)
    if heads is None:
        return _refuse("its braces or parentheses do not balance")

    edits: list[tuple[int, int, str]] = []
    outputs: list[tuple[int | None, str, str]] = []  # (location, type, name)
    inputs: list[tuple[str, str]] = []
    for head in heads:
        words = head.words
        if "out" not in words and "in" not in words:
            continue
        stripped = head.text.strip()
        lead = head.start + (len(head.text) - len(head.text.lstrip()))
        if head.terminator != ";":
            return _refuse("declares an interface block")
        m = _OUT_DECL.match(stripped) if "out" in words else _IN_DECL.match(stripped)
        if m is None:
            return _refuse(f"declares `{' '.join(stripped.split())}`, which the lowering does not handle")
        # Blank the qualifiers (not newlines), keeping `type name;` as a plain global on its line.
        edits.append((lead, lead + m.start("type"), re.sub(r"[^\n]", " ", stripped[: m.start("type")])))
        if "out" in words:
            outputs.append((int(m["loc"]) if m["loc"] is not None else None, m["type"], m["name"]))
        else:
            inputs.append((m["type"], m["name"]))
    if not outputs:
        return _refuse("declares no outputs")

    # Locations: annotated as written; one unannotated output is location 0; several must be
    # named outColorN, as the fragment path binds them.
    located: list[tuple[int, str, str]] = []
    plain = [o for o in outputs if o[0] is None]
    if plain and len(plain) != len(outputs):
        return _refuse("mixes outputs with and without `layout(location = N)`")
    for loc, type_name, name in outputs:
        if loc is None:
            if len(plain) == 1:
                loc = 0
            else:
                named = _OUT_COLOR_NAME.match(name)
                if named is None:
                    return _refuse("has several outputs without `layout(location = N)`")
                loc = int(named.group(1))
        located.append((loc, type_name, name))
    if len({loc for loc, _t, _n in located}) != len(located):
        return _refuse("writes one location twice")

    for type_name, name in inputs:
        if name not in varyings:
            return _refuse(f"takes `{name}`, which the vertex shader does not pass through")
        if varyings[name] != type_name:
            return _refuse(f"takes `{name}` as `{type_name}`, the vertex shader writes `{varyings[name]}`")

    if mipmapped:
        unsafe = implicit_lod_on(code, set(mipmapped), inputs, lods, edits)
        if unsafe:
            return _refuse(unsafe)

    formats = _attachment_formats(attachments)
    stores: list[str] = []
    declarations: list[str] = []
    slot_images: list[str | None] = [None] * len(formats)
    slot_formats: list[ImageFormat | None] = [None] * len(formats)
    for loc, type_name, name in sorted(located):
        if loc >= len(formats) or formats[loc] is None:
            continue
        fmt = formats[loc]
        if isinstance(fmt, str):
            return _refuse(f"writes `{fmt[4:]}`, which image load/store cannot hold")
        if fmt.kind != _type_kind(type_name):
            return _refuse(f"writes `{type_name} {name}` to a `{fmt.qualifier}` target")
        image = OUTPUT_IMAGE.format(loc)
        slot_images[loc] = image
        slot_formats[loc] = fmt
        declarations.append(f"layout({fmt.qualifier}) uniform writeonly {fmt.image_type} {image};")
        stores.append(f"    imageStore({image}, {_PIXEL}, {_store_value(fmt.kind, type_name, name)});")

    # Token rewrites in code (directives included: a macro may spell them).
    for m in re.finditer(r"\bgl_FragCoord\b", code):
        edits.append((m.start(), m.end(), _FRAG_COORD))
    mains = list(re.finditer(r"\bmain\b", code))
    if not re.search(r"\bvoid\s+main\s*\(\s*(?:void\s*)?\)\s*\{", body):
        return _refuse("has no `void main()`")
    for m in mains:
        edits.append((m.start(), m.end(), _ENTRY))
    number = int(version.group(1))
    profile = version.group(2) or ""
    edits.append((version.start(), version.end(), f"#version {max(number, 430)}{profile}"))

    text = fragment_text
    for start, end, replacement in sorted(edits, reverse=True):
        text = text[:start] + replacement + text[end:]
    if not text.endswith("\n"):
        text += "\n"
    setters = []
    for type_name, name in inputs:
        uv = f"(vec2({_PIXEL}) + 0.5) / vec2({SIZE_UNIFORM})"
        setters.append(f"    {name} = {uv};" if type_name == "vec2" else f"    {name} = vec3({uv}, 0.0);")
    tail = [
        "// enigma-pack: compute entry point of the lowered pass (the lines above keep their numbers)",
        f"layout(local_size_x = {LOCAL_SIZE[0]}, local_size_y = {LOCAL_SIZE[1]}) in;",
        f"uniform ivec2 {SIZE_UNIFORM};",
        *declarations,
        "void main() {",
        f"    ivec2 {_PIXEL} = ivec2(gl_GlobalInvocationID.xy);",
        f"    if (any(greaterThanEqual({_PIXEL}, {SIZE_UNIFORM}))) {{",
        "        return;",
        "    }",
        *setters,
        f"    {_ENTRY}();",
        *stores,
        "}",
        "",
    ]
    return Lowering(text + "\n".join(tail), None, tuple(slot_images), tuple(slot_formats))


def lower_fragment(fragment_text: str, vertex_text: str, attachments, *, mipmapped=(), lods=None) -> str | None:
    """Compute GLSL equivalent to a fullscreen fragment program, or None when not certainly equal.

    See :func:`explain_lowering` for the arguments; this returns only its source.

    Examples:
        >>> vs = '''#version 330 core
        ... in vec3 vaPosition; in vec2 vaUV0; out vec2 uv;
        ... void main() { uv = vaUV0; gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0); }'''
        >>> fs = '''#version 330 core
        ... in vec2 uv;
        ... layout(location = 0) out vec4 color;
        ... void main() { color = vec4(uv, gl_FragCoord.x, 1.0); }'''
        >>> src = lower_fragment(fs, vs, ["RGBA16F"])
        >>> lines = src.splitlines()
        >>> lines[0], lines[3].replace("gl_GlobalInvocationID", "ID")
        ('#version 430 core', 'void enigma_fragmentMain() { color = vec4(uv, vec4(vec2(ID.xy) + 0.5, 0.5, 1.0).x, 1.0); }')
        >>> lower_fragment(fs.replace("color =", "if (uv.x > 0.5) discard; color ="), vs, ["RGBA16F"]) is None
        True
        >>> lower_fragment(fs, vs, ["RGB16F"]) is None
        True
    """
    return explain_lowering(fragment_text, vertex_text, attachments, mipmapped=mipmapped, lods=lods).source


def resolve_mode(ctx, requested: str) -> str:
    """``compute`` or ``fragment`` for a requested mode; ``auto`` is compute on NVIDIA only.

    Raises:
        ValueError: ``requested`` is not one of :data:`FULLSCREEN_MODES`.
    """
    if requested not in FULLSCREEN_MODES:
        raise ValueError(f"fullscreen must be one of {', '.join(FULLSCREEN_MODES)}, not {requested!r}")
    if requested != "auto":
        return requested
    info = getattr(ctx, "info", {}) or {}
    driver = f"{info.get('GL_VENDOR', '')} {info.get('GL_RENDERER', '')}".lower()
    # Data-centre NVIDIA parts have little raster hardware: compute wins by ~15x (measured on an H100).
    # llvmpipe and other drivers run both alike, and the fragment path is the reference.
    return "compute" if "nvidia" in driver else "fragment"


# -- pipeline integration --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class LoweringEntry:
    """How one fullscreen pass runs.

    Attributes:
        pass_id: The manifest pass id.
        program: Its program key.
        mode: ``compute`` or ``fragment``.
        reason: Why it stays a fragment pass (None when lowered).
    """

    pass_id: str
    program: str
    mode: str
    reason: str | None = None


@dataclass(slots=True)
class _LoweredPass:
    program: CompiledProgram  # the compute shader
    outputs: tuple[str | None, ...]
    formats: tuple[ImageFormat | None, ...]
    size: tuple[int, int]
    dropped: bool  # some attachment is not written (missing target or another size)


class FullscreenLowering:
    """The lowered fullscreen passes of one pipeline, planned once after its programs compile.

    Use :meth:`plan`; the pipeline calls :meth:`run` from its fullscreen runner.
    """

    def __init__(self, mode: str) -> None:
        self.mode = mode
        self.entries: list[LoweringEntry] = []
        self._passes: dict[int, _LoweredPass] = {}
        # (program, formats, mipmapped) -> (compiled, outputs, formats), or why it was refused.
        self._programs: dict[tuple, tuple | str] = {}

    @classmethod
    def plan(cls, pipe, requested: str = "auto") -> FullscreenLowering:
        """Lower what can be lowered of ``pipe``'s fullscreen passes for the ``requested`` mode."""
        mode = resolve_mode(pipe.ctx, requested)
        plan = cls(mode)
        for index, spec in enumerate(pipe.passes):
            if spec.get("kind") != "fullscreen":
                continue
            key = str(spec.get("program", ""))
            if mode == "compute":
                reason = plan._lower_pass(pipe, index, spec)
            elif requested == "auto":
                reason = "`auto` keeps fragment passes on this driver"
            else:
                reason = "fullscreen mode is `fragment`"
            mode_used = "fragment" if reason else "compute"
            plan.entries.append(LoweringEntry(str(spec.get("id", "")), key, mode_used, reason))
        return plan

    def _lower_pass(self, pipe, index: int, spec: dict) -> str | None:
        key = str(spec.get("program", ""))
        record = (pipe.manifest.get("programs") or {}).get(key) or {}
        stages = record.get("stages") or {}
        if key not in pipe.programs or pipe.programs[key].compute:
            return "its program did not compile as a fragment program"
        if set(stages) != {"vertex", "fragment"}:
            return "its program has stages besides vertex and fragment"
        if not spec.get("compute_eligible"):
            return "the compiler marked it ineligible (derivatives, `discard` or blending)"
        blends = [a.get("blend", "off") for a in spec.get("attachments") or []]
        if any(b != "off" for b in blends) or spec.get("blend", "off") != "off":
            return "it blends"
        if spec.get("scale"):
            return "it draws a scaled viewport"
        if spec.get("group") == "final":
            layouts, size, dropped = [_output_layout()], pipe.size, False
        else:
            layouts, size, dropped = _pass_layouts(pipe, spec)
            if size is None:
                return "it writes no allocated target"
        mipmapped = _mipmapped_samplers(pipe, index, spec, pipe.programs[key])
        lods = _screen_lods(pipe, spec, pipe.programs[key], mipmapped, size)
        cache_key = (key, tuple(_layout_key(lay) for lay in layouts), tuple(sorted(mipmapped)),
                     tuple(sorted(lods.items())))
        cached = self._programs.get(cache_key)
        if cached is None:
            texts = {stage: read_stage(pipe.root, stages[stage]) for stage in ("vertex", "fragment")}
            result = explain_lowering(texts["fragment"], texts["vertex"], layouts, mipmapped=mipmapped,
                                      lods=lods)
            if result.source is None:
                cached = result.reason or "it cannot be lowered"
            else:
                cached = _compile(pipe, key, result)
            self._programs[cache_key] = cached
        if isinstance(cached, str):
            return cached
        program, outputs, formats = cached
        self._passes[index] = _LoweredPass(program, outputs, formats, size, dropped)
        return None

    def lowered(self, index: int) -> bool:
        """Whether pass ``index`` runs as compute."""
        return index in self._passes

    def run(self, pipe, index: int, spec: dict, frame) -> bool:
        """Run pass ``index`` as its compute dispatch; False (nothing done) when it is not lowered."""
        lowered = self._passes.get(index)
        if lowered is None:
            return False
        cp = lowered.program
        final = spec.get("group") == "final"
        if final:
            colors: list[tuple[str, str]] = []
            textures = [pipe.output.ensure()]
        else:
            colors = attachments(pipe, spec)
            if lowered.dropped:
                # The fragment path's warnings for outputs it drops (same keys, said once).
                framebuffer(pipe, spec, colors, None)
            textures = [pipe.targets.texture(n, s) if image is not None else None
                        for (n, s), image in zip(colors, lowered.outputs)]
        overlay, _ = pass_uniforms(frame, spec)
        apply_uniforms(pipe, cp, frame, overlay)
        pipe.binder.bind(index, cp, spec, pipe.progress.latest)
        unit = sum(1 for name in cp.writer.images if not name.startswith("enigma_Lowered"))
        for image, fmt, tex in zip(lowered.outputs, lowered.formats, textures):
            if image is None or tex is None:
                continue
            tex.bind_to_image(unit, read=False, write=True, format=fmt.gl_enum)
            cp.writer.set_unit(image, unit)
            unit += 1
        cp.program[SIZE_UNIFORM].value = lowered.size
        w, h = lowered.size
        mode = pipe.draw_mode(index)
        if mode == "probe":
            cp.program.run(1, 1, 1)
        elif mode == "full":
            cp.program.run(math.ceil(w / LOCAL_SIZE[0]), math.ceil(h / LOCAL_SIZE[1]), 1)
        # Later passes sample, blend onto, copy or read back what the images wrote.
        pipe.ctx.memory_barrier()
        for name, side in colors:
            if pipe.targets.has(name):
                pipe.progress.latest[name] = pipe.targets.side_of(name, side)
        if final:
            pipe.progress.final_done = True
        return True

    def release(self) -> None:
        """Free the compute programs."""
        for cached in self._programs.values():
            if not isinstance(cached, str):
                cached[0].program.release()
        self._programs.clear()
        self._passes.clear()


def _output_layout():
    return layout_for("RGBA8")


def _layout_key(layout) -> tuple:
    if layout is None:
        return ()
    return (layout.components, layout.dtype, layout.internal_format, layout.integer)


def _pass_layouts(pipe, spec: dict):
    """Per slot the layout written (None where the fragment path drops the write), the size, and
    whether any write is dropped; mirrors ``RenderTargets.framebuffer``'s size rule."""
    attachments = sorted(spec.get("attachments") or [], key=lambda a: a.get("slot", 0))
    names = [a.get("target", "") for a in attachments]
    specs = pipe.targets.specs
    sizes = [specs[n].size if n in specs else None for n in names]
    ref = next((s for s in sizes if s is not None), None)
    layouts = []
    for name, size in zip(names, sizes):
        layouts.append(specs[name].layout if size is not None and size == ref else None)
    return layouts, ref, any(lay is None for lay in layouts)


def _mipmapped_samplers(pipe, index: int, spec: dict, cp) -> set[str]:
    """Samplers of ``cp`` whose texture may be sampled through mip levels while pass ``index`` runs.

    A target samples its levels from the pass that generates them (``mipmaps``) until the end of
    the frame, and only on the side that was generated; earlier passes, and passes reading the
    other side, see level 0 alone whatever level of detail they ask for. A side the manifest does
    not name counts as the generated one. Custom textures with mipmaps always count.
    """
    generated: dict[str, set[str | None]] = {}
    for earlier in pipe.passes[: index + 1]:
        for name in earlier.get("mipmaps") or []:
            generated.setdefault(name, set()).add((earlier.get("reads") or {}).get(name))
    textures = {t.get("name") for t in pipe.manifest.get("textures") or [] if t.get("mipmaps")}
    reads = spec.get("reads") or {}
    out = set()
    for name in cp.writer.samplers:
        target = target_for(name, spec, cp)
        sides = generated.get(target)
        if name in textures or (sides and (None in sides or reads.get(target) in sides or target not in reads)):
            out.add(name)
    return out


def _screen_lods(pipe, spec: dict, cp, mipmapped: set[str], size) -> dict[str, float]:
    """Sampler -> the level of detail a fragment version derives for ``texture(S, screen uv)``.

    The screen coordinate of a fullscreen pass changes by one pass texel per pixel, so GL's scale
    factor is the texture's size over the pass's, and the level ``log2`` of its larger axis. Known
    for render targets (their size is fixed by the manifest), not for custom textures.
    """
    out: dict[str, float] = {}
    if size is None:
        return out
    for name in mipmapped:
        target = target_for(name, spec, cp)
        tspec = pipe.targets.specs.get(target)
        if tspec is None or tspec.size is None:
            continue
        tw, th = tspec.size
        out[name] = math.log2(max(tw / size[0], th / size[1]))
    return out


def _compile(pipe, key: str, result: Lowering):
    try:
        program = pipe.ctx.compute_shader(result.source)
    except moderngl.Error as exc:
        first = next((ln.strip() for ln in str(exc).splitlines() if "error" in ln.lower()), "")
        return f"the driver rejected the lowered program ({first or 'no log'})"
    cp = CompiledProgram(key, program, UniformWriter(program), compute=True, local_size=(*LOCAL_SIZE, 1))
    return cp, result.outputs, result.formats
