"""Compatibility-profile GLSL rewritten for the runtime's core context (runtime/compat.py), and the
runtime removing unused functions before compiling, as Iris does."""

from __future__ import annotations

import numpy as np
import pytest

from enigma_pack.core.glsl.compat import needs_core_rewrite, to_core
from enigma_pack.core.glsl.unused import remove_unused_functions

# -- which texts are rewritten --------------------------------------------------------------------

VERSIONS = [
    ("110", "#version 110\n", True),
    ("120", "#version 120\n", True),
    ("130", "#version 130\n", True),
    ("150", "#version 150\n", False),
    ("330-core", "#version 330 core\n", False),
    ("400-compatibility", "#version 400 compatibility\n", True),
    ("460-compatibility", "  #  version 460 compatibility\n", True),
    ("300-es", "#version 300 es\n", False),
    ("none", "void main() {}\n", False),
]


@pytest.mark.parametrize("text, rewrite", [c[1:] for c in VERSIONS], ids=[c[0] for c in VERSIONS])
def test_which_versions_are_rewritten(text, rewrite):
    assert needs_core_rewrite(text) is rewrite
    if not rewrite:
        assert to_core(text, "fragment").text == text and not to_core(text, "fragment").changed


@pytest.mark.parametrize("version, expected", [("120", "330 core"), ("400 compatibility", "400 core"),
                                               ("430 compatibility", "430 core")])
def test_new_version_is_core_and_never_older_than_330(version, expected):
    out = to_core(f"#version {version}\nvoid main() {{}}\n", "vertex").text
    assert out.splitlines()[0] == f"#version {expected}"


# -- the rewrites ---------------------------------------------------------------------------------

REWRITES = [
    ("vertex-position", "vertex", "gl_Position = gl_Vertex;", "gl_Position = vec4(vaPosition + chunkOffset, 1.0);",
     ["in vec3 vaPosition;", "uniform vec3 chunkOffset;"]),
    ("vertex-texcoord", "vertex", "uv = gl_MultiTexCoord0.xy;", "uv = vec4(vaUV0, 0.0, 1.0).xy;", ["in vec2 vaUV0;"]),
    ("vertex-lightmap", "vertex", "lm = (gl_TextureMatrix[1] * gl_MultiTexCoord1).xy;", None, ["in ivec2 vaUV2;"]),
    ("vertex-color-normal", "vertex", "c = gl_Color; n = gl_NormalMatrix * gl_Normal;",
     "c = vaColor; n = normalMatrix * vaNormal;", ["in vec4 vaColor;", "uniform mat3 normalMatrix;", "in vec3 vaNormal;"]),
    ("ftransform", "vertex", "gl_Position = ftransform();",
     "gl_Position = (projectionMatrix * modelViewMatrix * vec4(vaPosition + chunkOffset, 1.0));",
     ["uniform mat4 projectionMatrix;", "uniform mat4 modelViewMatrix;"]),
    ("mvp", "vertex", "p = gl_ModelViewProjectionMatrix * v;", "p = (projectionMatrix * modelViewMatrix) * v;",
     ["uniform mat4 modelViewMatrix;", "uniform mat4 projectionMatrix;"]),
    ("texture-matrix", "vertex", "t = gl_TextureMatrix[0] * t;", "t = textureMatrix * t;", ["uniform mat4 textureMatrix;"]),
    ("attribute-varying-vertex", "vertex", "attribute vec4 mc_Entity; varying vec2 uv;", "in vec4 mc_Entity; out vec2 uv;", []),
    ("varying-fragment", "fragment", "varying vec2 uv;", "in vec2 uv;", []),
    ("fragcolor", "fragment", "gl_FragColor = c;", "iris_FragData0 = c;", ["layout(location = 0) out vec4 iris_FragData0;"]),
    ("fragdata", "fragment", "gl_FragData[0] = a; gl_FragData[ 2 ] = b;", "iris_FragData0 = a; iris_FragData2 = b;",
     ["layout(location = 0) out vec4 iris_FragData0;", "layout(location = 2) out vec4 iris_FragData2;"]),
    ("texture2d", "fragment", "c = texture2D(s, uv) + texture2DLod(s, uv, 2.0);", "c = texture(s, uv) + textureLod(s, uv, 2.0);", []),
    ("shadow2d", "fragment", "v = shadow2D(sh, vec3(f(a, b), 0.5)).r;", "v = vec4(texture(sh, vec3(f(a, b), 0.5))).r;", []),
    ("fog", "fragment", "c = mix(c, gl_Fog.color, 0.5) * gl_Fog.density;", "c = mix(c, vec4(fogColor, 1.0), 0.5) * fogDensity;",
     ["uniform vec3 fogColor;", "uniform float fogDensity;"]),
    ("legacy-varyings", "fragment", "c = gl_Color * gl_TexCoord[0];", "c = iris_FrontColor * iris_TexCoord0;",
     ["in vec4 iris_FrontColor;", "in vec4 iris_TexCoord0;"]),
]


@pytest.mark.parametrize("stage, line, expected, decls", [c[1:] for c in REWRITES], ids=[c[0] for c in REWRITES])
def test_rewrites(stage, line, expected, decls):
    r = to_core(f"#version 120\n{line}\n", stage)
    lines = r.text.split("\n")
    # Declarations sit between #version and a `#line 2`; then the body on its own line numbers.
    marker = lines.index("#line 2") if "#line 2" in lines else 0
    assert (marker == 0) == (not decls)
    rewritten = lines[marker + 1]
    if expected is not None:
        assert rewritten == expected
    assert "gl_" not in rewritten.replace("gl_Position", "")
    for d in decls:
        assert d in lines[1:marker], (d, lines[:marker])
    assert r.changed and r.rewrites


def test_declarations_are_not_repeated_or_added_when_the_pack_declares_them():
    src = "#version 120\nuniform mat4 modelViewMatrix;\nvoid main() { gl_Position = gl_ModelViewMatrix * gl_Vertex + gl_Vertex; }\n"
    r = to_core(src, "vertex")
    assert r.text.count("uniform mat4 modelViewMatrix;") == 1
    assert r.text.count("in vec3 vaPosition;") == 1


def test_a_name_in_a_comment_after_a_qualifier_is_no_declaration():
    # Alpha Piscium's Base.glsl: the word `in` and the name `vaPosition` in one comment.
    src = ('#version 460 compatibility\nuniform vec3 chunkOffset; // used with in "vaPosition"\n'
           "/* in vec3 modelViewMatrix */\nvoid main() { gl_Position = ftransform(); }\n")
    r = to_core(src, "vertex")
    assert r.text.count("in vec3 vaPosition;") == 1
    assert r.text.count("uniform mat4 modelViewMatrix;") == 1
    assert r.text.count("uniform vec3 chunkOffset;") == 1  # declared by the pack, not again
    assert len(r.text.splitlines()) >= len(src.splitlines())


def test_sampler_named_texture_is_renamed_before_the_function():
    src = "#version 120\nuniform sampler2D texture;\nvarying vec2 uv;\nvoid main() { gl_FragColor = texture2D(texture, uv); }\n"
    body = to_core(src, "fragment").text
    assert "uniform sampler2D gtexture;" in body and "texture(gtexture, uv)" in body


def test_extensions_are_hoisted_above_the_declarations_and_leave_their_line_empty():
    src = "#version 120\n#line 1 0\nvarying vec2 uv;\n#extension GL_ARB_gpu_shader5 : enable\nvoid main() { gl_FragColor = vec4(uv, 0.0, 1.0); }\n"
    lines = to_core(src, "fragment").text.split("\n")
    assert lines[1] == "#extension GL_ARB_gpu_shader5 : enable"
    assert lines[2].startswith("layout(location = 0) out vec4")
    marker = lines.index("#line 2")
    assert lines[marker + 3] == ""  # where the #extension was


def test_extension_inside_a_conditional_stays_in_place():
    src = "#version 120\n#ifdef X\n#extension GL_ARB_gpu_shader5 : require\n#endif\nvoid main() { gl_FragColor = vec4(1.0); }\n"
    lines = to_core(src, "fragment").text.split("\n")
    assert "#extension GL_ARB_gpu_shader5 : require" in lines[lines.index("#line 2"):]


def test_extensions_glsl_330_has_built_in_are_dropped_keeping_lines():
    """`GL_EXT_gpu_shader4 : require` would fail on a core context that does not list it; its
    features are GLSL 3.30's, so the rewrite empties the line (inside a conditional too)."""
    src = ("#version 120\n#extension GL_EXT_gpu_shader4 : require\n#ifdef X\n#extension GL_ARB_shader_texture_lod : enable\n"
           "#endif\nvoid main() { gl_FragColor = vec4(1.0); }\n")
    out = to_core(src, "fragment")
    assert "#extension" not in out.text
    body = out.text.split("\n")[out.text.split("\n").index("#line 2"):]
    assert body[1] == "" and body[3] == "" and body[2] == "#ifdef X"


# -- against the real driver ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def ctx(gl):
    return gl  # the shared runtime context of conftest


@pytest.mark.gl
@pytest.mark.parametrize("error_line", [3, 6, 9])
def test_driver_reports_the_original_line_after_the_rewrite(ctx, error_line):
    """A compile error in a rewritten 1.20 program is reported at the line it has in the input."""
    import moderngl

    lines = ["#version 120", "varying vec2 uv;", "uniform sampler2D tex;", "void main() {",
             "    vec4 c = texture2D(tex, uv);", "    c *= 2.0;", "    c += vec4(0.1);", "    c.a = 1.0;",
             "    gl_FragData[0] = c;", "}"]
    lines[error_line - 1] += " undeclaredThing;"
    vs = "#version 330 core\nin vec3 vaPosition;\nout vec2 uv;\nvoid main() { uv = vaPosition.xy; gl_Position = vec4(vaPosition, 1.0); }\n"
    text = to_core("\n".join(lines) + "\n", "fragment").text
    with pytest.raises(moderngl.Error) as info:
        ctx.program(vertex_shader=vs, fragment_shader=text)
    log = str(info.value)
    assert f"0:{error_line}(" in log or f"0({error_line})" in log, log


@pytest.mark.gl
def test_a_compatibility_profile_pack_renders(make_pack, tmp_path, ctx):
    """A #version 120 pack in the OptiFine style (ftransform, gl_MultiTexCoord0, texture2D, gl_FragData)
    renders through the core-profile runtime, with an unused helper that names an undeclared
    uniform (Iris removes such functions; so does the runtime)."""
    from enigma_pack.build import build_pack
    from enigma_pack.core.manifest import load
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    pack = make_pack({
        "shaders/composite.vsh": "#version 120\nvarying vec2 uv;\nvarying vec2 lm;\nvarying vec4 tint;\nvoid main() {\n"
                                 "    gl_Position = ftransform();\n"
                                 "    uv = (gl_TextureMatrix[0] * gl_MultiTexCoord0).xy;\n"
                                 "    lm = (gl_TextureMatrix[1] * gl_MultiTexCoord1).xy;\n"
                                 "    tint = gl_Color * vec4(gl_NormalMatrix * gl_Normal, 1.0);\n}\n",
        "shaders/composite.fsh": "#version 120\nvarying vec2 uv;\nvarying vec2 lm;\nvarying vec4 tint;\nuniform sampler2D gcolor;\n"
                                 "vec3 unusedHelper() { return vec3(notDeclaredAnywhere); }\n"
                                 "void main() {\n    vec4 c = texture2D(gcolor, uv);\n"
                                 "/* DRAWBUFFERS:0 */\n    gl_FragData[0] = vec4(uv.x, 0.5, 0.25, 1.0) + (c + vec4(lm, 0.0, 0.0) + tint) * 0.0;\n}\n",
    })
    out = tmp_path / "m"
    result = build_pack(pack, out)
    assert result.ok, [d.concise() for d in result.errors]
    pipe = Pipeline.from_manifest(load(out), out, ctx, (32, 18))
    try:
        image = pipe.render(load_scene(None), meshes={}, atlas=np.full((4, 4, 4), 255, np.uint8))
        assert set(pipe.compat_programs) >= {"composite"}
    finally:
        pipe.release()
    # Green and blue are the constants; red follows the texture coordinate across the screen.
    assert np.all(np.abs(image[..., 1].astype(int) - 128) <= 1) and np.all(np.abs(image[..., 2].astype(int) - 64) <= 1)
    red = image[0, :, 0].astype(int)
    assert red[0] < 10 and red[-1] > 245 and np.all(np.diff(red) >= 0)


def test_unused_function_removal_keeps_every_line():
    src = "#version 330 core\nfloat unused() {\n    return missing;\n}\nvoid main() {}\n"
    out, names = remove_unused_functions(src)
    assert "missing" not in out and out.count("\n") == src.count("\n") and "unused" in names
