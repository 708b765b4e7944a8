"""Compatibility-profile GLSL turned into core-profile GLSL with the same lines, for the core context.

Most Iris/OptiFine packs are written against the compatibility profile (`#version 120`, or
`#version 400 compatibility`): fixed-function inputs (`gl_Vertex`, `gl_MultiTexCoord0`, `gl_Color`),
matrices (`gl_ModelViewMatrix`, `gl_TextureMatrix[1]`), legacy outputs (`gl_FragData[i]`) and
functions (`texture2D`). The runtime renders with a core context, and Iris itself rewrites such
programs before compiling them; this module does the same job, written for this project from the
GLSL specifications (the legacy names and what they mean, GLSL 1.20 / 4.60 §7), not from Iris.

Every rewrite keeps the line numbers: replacements happen inside their line, `#extension` lines are
moved to the top and leave an empty line behind, and the declarations the rewrites need are added
right after `#version`, followed by a `#line` directive that puts the rest back on its original
numbers. So driver messages keep pointing at the right pack lines through the manifest's source map. A text that already is core profile
(`#version 150` or newer without `compatibility`) is returned unchanged.

Only what the runtime feeds is mapped: its vertex attributes (`vaPosition`, `vaColor`, `vaUV0`,
`vaUV2`, `vaNormal`) and matrix uniforms (`modelViewMatrix`, `projectionMatrix`, `normalMatrix`,
`textureMatrix`, their inverses, `chunkOffset`), and the fog uniforms it computes.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from .comments import code_view
from .unused import mask_source
from .words import word_findall, word_finditer, word_search, word_sub

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_VERSION = re.compile(r"^[ \t]*#[ \t]*version[ \t]+(\d+)(?:[ \t]+(\w+))?[ \t]*$", re.M)
_EXTENSION = re.compile(r"^[ \t]*#[ \t]*extension\b.*$")
_IF = re.compile(r"^[ \t]*#[ \t]*(if|ifdef|ifndef)\b")
_ENDIF = re.compile(r"^[ \t]*#[ \t]*endif\b")

# The light map's texture matrix: OptiFine's lightmap coordinates run 0..240 (levels × 16); the
# matrix maps them onto the centres of a 16-texel lightmap (coord / 256 + 1/32).
_LIGHTMAP_MATRIX = ("mat4(vec4(0.00390625, 0.0, 0.0, 0.0), vec4(0.0, 0.00390625, 0.0, 0.0), "
                    "vec4(0.0, 0.0, 0.00390625, 0.0), vec4(0.03125, 0.03125, 0.03125, 1.0))")

# name -> (replacement, declarations it needs)
_VERTEX_INPUTS = {
    "gl_Vertex": ("vec4(vaPosition + chunkOffset, 1.0)", ("in vec3 vaPosition;", "uniform vec3 chunkOffset;")),
    "gl_Color": ("vaColor", ("in vec4 vaColor;",)),
    "gl_MultiTexCoord0": ("vec4(vaUV0, 0.0, 1.0)", ("in vec2 vaUV0;",)),
    "gl_MultiTexCoord1": ("vec4(vaUV2, 0.0, 1.0)", ("in ivec2 vaUV2;",)),
    "gl_MultiTexCoord2": ("vec4(vaUV2, 0.0, 1.0)", ("in ivec2 vaUV2;",)),
    "gl_Normal": ("vaNormal", ("in vec3 vaNormal;",)),
}
_MATRICES = {
    "gl_ModelViewMatrix": ("modelViewMatrix", ("uniform mat4 modelViewMatrix;",)),
    "gl_ModelViewMatrixInverse": ("modelViewMatrixInverse", ("uniform mat4 modelViewMatrixInverse;",)),
    "gl_ProjectionMatrix": ("projectionMatrix", ("uniform mat4 projectionMatrix;",)),
    "gl_ProjectionMatrixInverse": ("projectionMatrixInverse", ("uniform mat4 projectionMatrixInverse;",)),
    "gl_ModelViewProjectionMatrix": ("(projectionMatrix * modelViewMatrix)",
                                     ("uniform mat4 modelViewMatrix;", "uniform mat4 projectionMatrix;")),
    "gl_NormalMatrix": ("normalMatrix", ("uniform mat3 normalMatrix;",)),
}
_FOG = {
    "gl_Fog.color": ("vec4(fogColor, 1.0)", ("uniform vec3 fogColor;",)),
    "gl_Fog.density": ("fogDensity", ("uniform float fogDensity;",)),
    "gl_Fog.start": ("fogStart", ("uniform float fogStart;",)),
    "gl_Fog.end": ("fogEnd", ("uniform float fogEnd;",)),
    "gl_Fog.scale": ("(1.0 / (fogEnd - fogStart))", ("uniform float fogStart;", "uniform float fogEnd;")),
}
# Legacy texture functions -> their overloaded core names: GLSL 1.10/1.20's, the `…ARB` forms of
# ARB_shader_texture_lod, and EXT_gpu_shader4's (texelFetch2D, textureSize2D, texture2DArray, the
# `…Offset` forms). NVIDIA's compiler accepts all of them in any 1.x program, with or without the
# extension line, so packs written on NVIDIA use them freely.
LEGACY_FUNCTIONS = {
    **{f"texture{d}": "texture" for d in ("1D", "2D", "3D", "Cube", "2DRect", "1DArray", "2DArray")},
    **{f"texture{d}Lod": "textureLod" for d in ("1D", "2D", "3D", "Cube", "1DArray", "2DArray")},
    **{f"texture{d}LodARB": "textureLod" for d in ("1D", "2D", "3D", "Cube")},
    **{f"texture{d}Grad{a}": "textureGrad" for d in ("1D", "2D", "3D", "Cube", "2DRect", "1DArray", "2DArray")
       for a in ("", "ARB")},
    **{f"texture{d}Proj": "textureProj" for d in ("1D", "2D", "3D", "2DRect")},
    **{f"texture{d}ProjLod{a}": "textureProjLod" for d in ("1D", "2D", "3D") for a in ("", "ARB")},
    **{f"texture{d}ProjGrad{a}": "textureProjGrad" for d in ("1D", "2D", "3D", "2DRect") for a in ("", "ARB")},
    **{f"texture{d}Offset": "textureOffset" for d in ("1D", "2D", "3D", "2DRect", "1DArray", "2DArray")},
    **{f"texture{d}LodOffset": "textureLodOffset" for d in ("1D", "2D", "3D", "1DArray", "2DArray")},
    **{f"texture{d}GradOffset": "textureGradOffset" for d in ("1D", "2D", "3D", "2DRect", "1DArray", "2DArray")},
    **{f"texture{d}ProjOffset": "textureProjOffset" for d in ("1D", "2D", "3D", "2DRect")},
    **{f"texture{d}ProjLodOffset": "textureProjLodOffset" for d in ("1D", "2D", "3D")},
    **{f"texelFetch{d}": "texelFetch" for d in ("1D", "2D", "3D", "2DRect", "1DArray", "2DArray", "Buffer")},
    **{f"texelFetch{d}Offset": "texelFetchOffset" for d in ("1D", "2D", "3D", "2DRect", "1DArray", "2DArray")},
    **{f"textureSize{d}": "textureSize" for d in ("1D", "2D", "3D", "Cube", "2DRect", "1DArray", "2DArray",
                                                   "Buffer")},
}
# shadow*() returned a vec4 (the comparison in every channel); texture() on a shadow sampler a float.
LEGACY_SHADOW_FUNCTIONS = {
    **{f"shadow{d}": "texture" for d in ("1D", "2D", "2DRect", "1DArray", "2DArray", "Cube")},
    **{f"shadow{d}Lod{a}": "textureLod" for d in ("1D", "2D", "1DArray") for a in ("", "ARB")},
    **{f"shadow{d}Proj": "textureProj" for d in ("1D", "2D", "2DRect")},
    **{f"shadow{d}ProjLod{a}": "textureProjLod" for d in ("1D", "2D") for a in ("", "ARB")},
    **{f"shadow{d}Grad{a}": "textureGrad" for d in ("1D", "2D", "2DRect", "1DArray", "2DArray", "Cube")
       for a in ("", "ARB")},
    **{f"shadow{d}Offset": "textureOffset" for d in ("1D", "2D", "2DRect", "1DArray")},
    **{f"shadow{d}LodOffset": "textureLodOffset" for d in ("1D", "2D", "1DArray")},
}
# Extensions whose features GLSL 3.30 core has built in: after the rewrite their `#extension` line
# only earns a warning (`enable`) or an error (`require`) on drivers that do not list them in core.
_SUBSUMED_EXTENSIONS = re.compile(
    r"^[ \t]*#[ \t]*extension[ \t]+GL_(?:EXT_gpu_shader4|ARB_shader_texture_lod|EXT_texture_array|"
    r"ARB_texture_rectangle|ARB_explicit_attrib_location|ARB_draw_buffers|EXT_draw_buffers2|"
    r"ARB_texture_query_lod_disabled)\b.*$"
)
# Searched with `words` (the leading word boundary checked by hand: see that module).
_TEXTURE_SAMPLER = re.compile(r"uniform\s+sampler\w*\s+texture\s*;")
_UNSIGNED_INT = re.compile(r"unsigned\s+int\b")
_VARYING_OUT = re.compile(r"varying(\s+)out\b")
_FTRANSFORM = re.compile(r"ftransform\s*\(\s*\)")


def _indexed(name: str, index: int | None = None) -> re.Pattern:
    """``name[index]`` with any blanks (``None``: any decimal index, captured)."""
    return re.compile(re.escape(name) + r"\s*\[\s*" + (r"(\d+)" if index is None else str(index)) + r"\s*\]")


@dataclass(slots=True)
class CoreText:
    """The result of :func:`to_core`.

    Attributes:
        text: Core-profile GLSL (the input itself when nothing needed rewriting).
        changed: Whether anything was rewritten.
        rewrites: What was rewritten, one short phrase each (for notes and tests).
    """

    text: str
    changed: bool = False
    rewrites: list[str] = field(default_factory=list)


def _words(text: str, name: str):
    """Matches of identifier ``name`` in ``text`` (not part of a longer name, not a member after `.`).

    The literal comes first in the pattern and the preceding character is checked by hand: a
    leading look-behind keeps the regex engine from scanning for the literal, ~40 times slower on
    the 200 KB stages real packs flatten to.
    """
    for m in re.finditer(re.escape(name) + r"(?![A-Za-z0-9_])", text):
        before = text[m.start() - 1] if m.start() else " "
        if not (before.isalnum() or before in "_."):
            yield m


def _replace_words(text: str, name: str, replacement: str) -> tuple[str, int]:
    """``text`` with every identifier ``name`` replaced, and how many there were."""
    out, pos, count = [], 0, 0
    for m in _words(text, name):
        out.append(text[pos:m.start()])
        out.append(replacement)
        pos = m.end()
        count += 1
    out.append(text[pos:])
    return "".join(out), count


def needs_core_rewrite(text: str) -> bool:
    """True when ``text`` declares the compatibility profile or a pre-1.50 version."""
    m = _VERSION.search(text)
    if m is None:
        return False
    version, profile = int(m.group(1)), (m.group(2) or "").lower()
    return profile == "compatibility" or (version < 150 and profile != "es")


_STORAGE = re.compile(r"\b(?:in|uniform|attribute|varying|out)\b")


def _declared(text: str, name: str) -> bool:
    """Whether a storage qualifier stands before ``name`` in its statement (``\\b(?:in|uniform|…)\\b
    [^;{}]*\\bname\\b``): each ``name`` is found by its literal, then the text back to the statement's
    start is searched for a qualifier (the one-pattern search backtracked through every statement).

    Examples:
        >>> _declared("uniform vec3 a, chunkOffset;", "chunkOffset"), _declared("x = chunkOffset;", "chunkOffset")
        (True, False)
    """
    for m in word_finditer(re.compile(re.escape(name) + r"\b"), text):
        p = m.start()
        q = max(text.rfind(";", 0, p), text.rfind("{", 0, p), text.rfind("}", 0, p))
        if _STORAGE.search(text, q + 1, p):
            return True
    return False


def _wrap_calls(text: str, name: str, inner: str, rewrites: list[str]) -> str:
    """``name(args)`` -> ``vec4(inner(args))``, with the argument parentheses matched."""
    out, pos = [], 0
    for m in _words(text, name):
        j = m.end()
        while j < len(text) and text[j] in " \t":
            j += 1
        if j >= len(text) or text[j] != "(" or m.start() < pos:
            continue
        depth, k = 0, j
        while k < len(text):
            if text[k] == "(":
                depth += 1
            elif text[k] == ")":
                depth -= 1
                if depth == 0:
                    break
            elif text[k] == "\n" and depth == 0:
                break
            k += 1
        if k >= len(text) or text[k] != ")":
            continue
        out.append(text[pos:m.start()])
        out.append(f"vec4({inner}{text[j:k + 1]})")
        pos = k + 1
        rewrites.append(f"{name}() -> vec4({inner}())")
    out.append(text[pos:])
    return "".join(out)


def to_core(text: str, stage: str) -> CoreText:
    """Rewrite compatibility-profile GLSL of one ``stage`` (``vertex``, ``fragment``, ``geometry``,
    ``tess_control``, ``tess_eval``, ``compute``) into core-profile GLSL with the same lines.

    Examples:
        >>> r = to_core("#version 120\\nvarying vec2 uv;\\nvoid main() { gl_FragColor = texture2D(tex, uv); }\\n", "fragment")
        >>> print(r.text)
        #version 330 core
        layout(location = 0) out vec4 iris_FragData0;
        #line 2
        in vec2 uv;
        void main() { iris_FragData0 = vec4(0); iris_FragData0 = texture(tex, uv); }
        <BLANKLINE>
    """
    if not needs_core_rewrite(text):
        return CoreText(text)
    rewrites: list[str] = []
    m = _VERSION.search(text)
    version = int(m.group(1))
    head, body = text[:m.start()], text[m.end():]
    new_version = f"#version {max(version, 330)} core"
    rewrites.append(f"#version {version}{' ' + m.group(2) if m.group(2) else ''} -> {new_version[9:]}")

    # #extension lines outside conditionals go right after #version (an empty line stays behind):
    # declarations must follow every #extension.
    extensions: list[str] = []
    lines = body.split("\n")
    depth = 0
    for i, line in enumerate(lines):
        if "#" not in line:
            continue  # every pattern below is a directive
        if _IF.match(line):
            depth += 1
        elif _ENDIF.match(line):
            depth = max(0, depth - 1)
        if _SUBSUMED_EXTENSIONS.match(line):
            rewrites.append(f"{line.strip()} -> (part of GLSL 3.30)")
            lines[i] = ""
        elif depth == 0 and _EXTENSION.match(line):
            extensions.append(line.strip())
            lines[i] = ""
    body = "\n".join(lines)

    needed: list[str] = []
    # Every identifier of the text, found in one pass: a rewrite runs only when its name occurs.
    # (Searching a large flattened stage once per legacy name, with a look-behind that defeats
    # the regex engine's literal scan, took ~0.1 s a stage on real packs.)
    present = set(_IDENT.findall(body))

    view: list[str] = ["", ""]  # (text, its code view): the view made once per text it is asked of

    def code(text: str) -> str:
        if view[0] is not text:
            view[:] = [text, code_view(text)]
        return view[1]

    def need(decls) -> None:
        for d in decls:
            name = d.rstrip(";").split()[-1]
            # A name the pack never wrote cannot be declared by it (and the declaration search
            # is the slow regex here); a declaration found is checked again without the comments
            # (Alpha Piscium: `uniform vec3 chunkOffset; // used with in "vaPosition"`).
            if d not in needed and not (name in present and _declared(body, name) and _declared(code(body), name)):
                needed.append(d)

    def sub(name: str, replacement: str, decls=()) -> None:
        nonlocal body
        if name not in present:
            return
        body, count = _replace_words(body, name, replacement)
        if count:
            need(decls)
            rewrites.append(f"{name} -> {replacement}")

    # A sampler called `texture` (common in 1.20 packs) would hide the core function of that name.
    texture_var = re.compile(r"(?<![A-Za-z0-9_.])texture(?![A-Za-z0-9_])(?!\s*\()")
    if "texture" in present and word_search(_TEXTURE_SAMPLER, body):
        body = texture_var.sub("gtexture", body)
        rewrites.append("sampler `texture` -> gtexture")

    # Storage qualifiers of 1.20 (and EXT_gpu_shader4's `varying out` fragment outputs, `unsigned int`).
    if "unsigned" in present and word_search(_UNSIGNED_INT, body):
        body = word_sub(_UNSIGNED_INT, "uint", body)
        rewrites.append("unsigned int -> uint")
    if stage == "vertex":
        sub("attribute", "in")
        sub("varying", "out")
    elif stage == "fragment":
        if "varying" in present and word_search(_VARYING_OUT, body):
            body = word_sub(_VARYING_OUT, lambda m: "out" + m.group(1) + " " * 7, body)
            rewrites.append("varying out -> out")
        sub("varying", "in")

    # Fixed-function vertex inputs and legacy varyings.
    if stage == "vertex":
        for name, (rep, decls) in _VERTEX_INPUTS.items():
            sub(name, rep, decls)
        if "ftransform" in present and word_search(_FTRANSFORM, body):
            body = word_sub(_FTRANSFORM, "(projectionMatrix * modelViewMatrix * vec4(vaPosition + chunkOffset, 1.0))", body)
            need(("uniform mat4 projectionMatrix;", "uniform mat4 modelViewMatrix;", "in vec3 vaPosition;",
                  "uniform vec3 chunkOffset;"))
            rewrites.append("ftransform() -> projectionMatrix * modelViewMatrix * position")
        sub("gl_FrontColor", "iris_FrontColor", ("out vec4 iris_FrontColor;",))
        sub("gl_FogFragCoord", "iris_FogFragCoord", ("out float iris_FogFragCoord;",))
        for k in sorted({int(x) for x in (word_findall(_indexed("gl_TexCoord"), body) if "gl_TexCoord" in present else ())}):
            body = word_sub(_indexed("gl_TexCoord", k), f"iris_TexCoord{k}", body)
            need((f"out vec4 iris_TexCoord{k};",))
            rewrites.append(f"gl_TexCoord[{k}] -> iris_TexCoord{k}")
    elif stage == "fragment":
        sub("gl_Color", "iris_FrontColor", ("in vec4 iris_FrontColor;",))
        sub("gl_FogFragCoord", "iris_FogFragCoord", ("in float iris_FogFragCoord;",))
        for k in sorted({int(x) for x in (word_findall(_indexed("gl_TexCoord"), body) if "gl_TexCoord" in present else ())}):
            body = word_sub(_indexed("gl_TexCoord", k), f"iris_TexCoord{k}", body)
            need((f"in vec4 iris_TexCoord{k};",))
            rewrites.append(f"gl_TexCoord[{k}] -> iris_TexCoord{k}")
        # Legacy outputs: each constant index becomes an output at that location.
        slots = sorted({int(x) for x in (word_findall(_indexed("gl_FragData"), body) if "gl_FragData" in present else ())})
        for k in slots:
            body = word_sub(_indexed("gl_FragData", k), f"iris_FragData{k}", body)
            need((f"layout(location = {k}) out vec4 iris_FragData{k};",))
            rewrites.append(f"gl_FragData[{k}] -> iris_FragData{k}")
        # Draw buffers below the highest one written get an output too (zero, below): a program that
        # writes only gl_FragData[1] leaves buffer 0 undefined, which blending turns into NaN on Mesa
        # (Bliss's rain); NVIDIA leaves it unchanged in practice.
        for k in range(max(slots) if slots else 0):
            if k not in slots:
                need((f"layout(location = {k}) out vec4 iris_FragData{k};",))
        if "gl_FragColor" in present:
            body, _ = _replace_words(body, "gl_FragColor", "iris_FragData0")
            need(("layout(location = 0) out vec4 iris_FragData0;",))
            rewrites.append("gl_FragColor -> iris_FragData0")

    # Matrices, in every stage.
    for name, (rep, decls) in _MATRICES.items():
        sub(name, rep, decls)
    for k in sorted({int(x) for x in (word_findall(_indexed("gl_TextureMatrix"), body) if "gl_TextureMatrix" in present else ())}):
        pattern = _indexed("gl_TextureMatrix", k)
        if k == 0:
            body = word_sub(pattern, "textureMatrix", body)
            need(("uniform mat4 textureMatrix;",))
        else:
            body = word_sub(pattern, _LIGHTMAP_MATRIX, body)
        rewrites.append(f"gl_TextureMatrix[{k}] -> {'textureMatrix' if k == 0 else 'the lightmap matrix'}")
    for name, (rep, decls) in _FOG.items():
        if "gl_Fog" in present and name in body:
            body = body.replace(name, rep)
            need(decls)
            rewrites.append(f"{name} -> {rep}")

    # Texture functions.
    for name, inner in LEGACY_SHADOW_FUNCTIONS.items():
        if name in present:
            body = _wrap_calls(body, name, inner, rewrites)
    for name, rep in LEGACY_FUNCTIONS.items():
        sub(name, rep)

    if stage == "fragment":
        body = _zero_outputs(body, needed, rewrites)

    # Declarations (after the hoisted #extension lines) go between #version and the body, and a
    # `#line` puts the body back on its own line numbers (GLSL 3.30+: the line after the directive
    # is the number given), so the driver's messages still match the flattened file.
    prelude = ""
    if extensions or needed:
        first_body_line = head.count("\n") + 2
        prelude = "".join("\n" + line for line in extensions + needed) + f"\n#line {first_body_line}"
    return CoreText(head + new_version + prelude + body, True, rewrites)


# A fragment output's type and name, and `main`'s head: searched with `words` (a word boundary
# checked by hand before the literal). No `layout(...)` prefix in the pattern: it never changes
# the groups, and an optional prefix tried at every position cost 3× the search.
_OUT_DECL = re.compile(
    r"out\s+(?:(?:highp|mediump|lowp|flat|smooth|noperspective|centroid)\s+)*"
    r"((?:[iu]?vec[234])|float|int|uint)\s+([A-Za-z_]\w*)\s*;"
)
_MAIN = re.compile(r"void\s+main\s*\(\s*(?:void)?\s*\)\s*\{")


def _zero_outputs(body: str, needed: list[str], rewrites: list[str]) -> str:
    """Start every fragment output at zero, on the line of ``main``'s ``{``.

    Packs written on NVIDIA read an output before writing it (``vec3 getSky(vec4 color, …)`` passed
    the output itself) or leave channels unwritten; NVIDIA starts outputs at zero in practice, Mesa
    leaves them undefined (llvmpipe: whatever the register held, NaN included).
    """
    masked = mask_source(body.split("\n")).text
    names = [(t, n) for t, n in (m.groups() for m in word_finditer(_OUT_DECL, masked))]
    names += [(t, n) for t, n in (m.groups() for m in (word_search(_OUT_DECL, d) for d in needed) if m)]
    main = word_search(_MAIN, masked)
    if main is None or not names:
        return body
    init = "".join(f" {n} = {t}(0);" for t, n in dict.fromkeys(names))
    rewrites.append("fragment outputs start at 0")
    return body[: main.end()] + init + body[main.end():]
