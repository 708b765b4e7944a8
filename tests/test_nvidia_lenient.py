"""Packs written against NVIDIA's lenient GLSL compiler render the way Iris on NVIDIA renders them, and lint
agrees with render on each: `texelFetch2D` / `texture2DLod` / `textureSize2D` in `#version 120` fragment
shaders with or without `#extension GL_EXT_gpu_shader4`, integer `%` and bit operators, `flat varying`,
`unsigned int` and `varying out`. Mesa rejects all of them in GLSL 1.20; the compat rewrite of the one
source preparation maps them onto GLSL 3.30 core, so every fixture computes a constant colour and the
test reads exact pixels."""

from __future__ import annotations

import numpy as np
import pytest

from enigma_pack.build import build_pack
from enigma_pack.core.glsl.compat import to_core
from enigma_pack.core.manifest import load
from enigma_pack.lint.run import LintOptions, lint_pack

VS = ("#version 120\nvarying vec2 uv;\n"
      "void main() {\n    gl_Position = ftransform();\n    uv = gl_MultiTexCoord0.xy;\n}\n")


def _fs(body: str, head: str = "", extension: str = "") -> str:
    return (f"#version 120\n{extension}uniform sampler2D gcolor;\nvarying vec2 uv;\n{head}"
            f"void main() {{\n{body}\n/* DRAWBUFFERS:0 */\n}}\n")


#: name -> (composite.vsh, composite.fsh, expected RGB of every pixel, portability codes lint reports)
CASES = {
    "texelFetch2D": (VS, _fs("    vec4 t = texelFetch2D(gcolor, ivec2(0, 0), 0);\n"
                             "    gl_FragData[0] = vec4(0.25, 0.5, 0.75, 1.0) + t * 0.0;"),
                     (64, 128, 191), {"EP316"}),
    "texelFetch2D-with-extension": (VS, _fs("    vec4 t = texelFetch2D(gcolor, ivec2(0, 0), 0);\n"
                                            "    gl_FragData[0] = vec4(0.25, 0.5, 0.75, 1.0) + t * 0.0;",
                                            extension="#extension GL_EXT_gpu_shader4 : enable\n"),
                                    (64, 128, 191), set()),
    "texture2DLod-in-fragment": (VS, _fs("    vec4 t = texture2DLod(gcolor, uv, 0.0);\n"
                                         "    gl_FragData[0] = vec4(0.5, 0.25, 0.0, 1.0) + t * 0.0;"),
                                 (128, 64, 0), {"EP319"}),
    "integer-operators": (VS, _fs("    int a = 7 % 4;\n    int b = (a << 2) | 1;\n    int c = b ^ 6;\n"
                                  "    int d = ~c & 15;\n"
                                  "    gl_FragData[0] = vec4(float(b), float(c), float(d), 255.0) / 255.0;"),
                          (13, 11, 4), {"EP317"}),
    "flat-varying": ("#version 120\nflat varying float level;\n"
                     "void main() {\n    gl_Position = ftransform();\n    level = 0.5;\n}\n",
                     _fs("    gl_FragData[0] = vec4(level, 1.0 - level, 0.0, 1.0);", head="flat varying float level;\n"),
                     (128, 128, 0), {"EP318"}),
    "output-read-before-written": (VS, "#version 450 compatibility\nuniform sampler2D gcolor;\nin vec2 uv;\n"
                                      "layout(location = 0) out vec4 color;\n"
                                      "void main() {\n    color.rgb += vec3(0.25, 0.5, 0.0);\n    color.a = 1.0;\n"
                                      "/* DRAWBUFFERS:0 */\n}\n",
                                   (64, 128, 0), set()),
    "unsigned-int-and-textureSize2D": (VS, _fs("    unsigned int u = 5u;\n    ivec2 size = textureSize2D(gcolor, 0);\n"
                                               "    gl_FragData[0] = vec4(float(u) / 255.0, size.x > 0 ? 1.0 : 0.0, 0.0, 1.0);",
                                               extension="#extension GL_EXT_gpu_shader4 : require\n"),
                                       (5, 255, 0), set()),
}


def _pack(make_pack, name: str):
    vs, fs, _, _ = CASES[name]
    return make_pack({"shaders/composite.vsh": vs, "shaders/composite.fsh": fs}, name=name.replace(" ", "_"))


def test_the_rewrite_leaves_no_legacy_name_behind():
    for name, (vs, fs, _, _) in CASES.items():
        out = to_core(fs, "fragment").text
        for legacy in ("texelFetch2D", "texture2DLod", "textureSize2D", "unsigned", "varying", "gl_FragData",
                       "GL_EXT_gpu_shader4"):
            assert legacy not in out, (name, legacy, out)
        assert out.split("\n")[0] in ("#version 330 core", "#version 450 core"), name


def test_fragment_outputs_start_at_zero_on_mains_line():
    """NVIDIA starts outputs at zero in practice; Mesa leaves them undefined (NaN on llvmpipe in a real
    pack that passed its output to a function before writing it)."""
    src = "#version 450 compatibility\nlayout(location = 0) out vec4 color;\n// void main() {\nvoid main() {\n    color.r = 1.0;\n}\n"
    out = to_core(src, "fragment").text.split("\n")
    assert out[2] == "// void main() {" and out[3] == "void main() { color = vec4(0);"
    legacy = to_core("#version 120\nvoid main() { gl_FragData[1] = vec4(1.0); }\n", "fragment").text
    # Buffer 0, below the one written, gets an output too (zero: blended, it leaves the target as it
    # was; undefined, blending turned it into NaN on Mesa in a real pack's rain).
    assert "layout(location = 0) out vec4 iris_FragData0;" in legacy
    assert "void main() { iris_FragData1 = vec4(0); iris_FragData0 = vec4(0); iris_FragData1 = vec4(1.0); }" in legacy


def test_varying_out_becomes_a_fragment_output():
    src = "#version 120\nvarying out vec4 extra;\nvoid main() { extra = vec4(1.0); }\n"
    out = to_core(src, "fragment").text
    assert "out         vec4 extra;" in out and "in out" not in out


@pytest.mark.gl
@pytest.mark.parametrize("name", sorted(CASES))
def test_renders_the_constant_and_lint_agrees(make_pack, tmp_path, gl, name):
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    pack = _pack(make_pack, name)
    expected, portability = CASES[name][2], CASES[name][3]
    linted = lint_pack(pack, LintOptions(use_cache=False))
    errors = [d.concise() for d in linted.diagnostics if d.severity.value == "error"]
    assert not errors, errors  # "renders here": the same prepared text the runtime compiles
    codes = {d.code for d in linted.diagnostics if d.code in {"EP316", "EP317", "EP318", "EP319"}}
    assert codes == portability, [d.concise() for d in linted.diagnostics]

    out = tmp_path / "built"
    built = build_pack(pack, out)
    assert built.ok, [d.concise() for d in built.errors]
    pipe = Pipeline.from_manifest(load(out), out, gl, (16, 9))
    try:
        image = pipe.render(load_scene(None), meshes={}, atlas=np.full((4, 4, 4), 255, np.uint8))
        assert "composite" in pipe.compat_programs
    finally:
        pipe.release()
    assert np.all(np.abs(image[..., :3].astype(int) - np.array(expected)) <= 1), (name, image[0, 0])


@pytest.mark.gl
def test_portable_verdict_compiles_the_text_as_written(make_pack, gl):
    """A construct no text rule knows (a `switch`, GLSL 1.30, in a 1.20 program) is found by compiling the
    program as written on the driver's compatibility profile: EP407 at its line, while the render
    verdict (the core rewrite) has no error, and `--portability off` skips it."""
    fs = _fs("    int k = 1;\n    vec4 c = vec4(0.0);\n    switch (k) {\n        case 1: c = vec4(1.0, 0.0, 0.0, 1.0); break;\n"
             "        default: c = vec4(0.0);\n    }\n    gl_FragData[0] = c;")
    pack = make_pack({"shaders/composite.vsh": VS, "shaders/composite.fsh": fs}, name="switch120")
    linted = lint_pack(pack, LintOptions(use_cache=False))
    assert not linted.errors, [d.concise() for d in linted.errors]
    portable = [d for d in linted.diagnostics if d.code == "EP407"]
    switch_line = fs.split("\n").index("    switch (k) {") + 1
    assert portable and portable[0].span.path == "shaders/composite.fsh", [d.concise() for d in linted.diagnostics]
    assert any(d.span.line == switch_line for d in portable), [d.concise() for d in portable]
    off = lint_pack(pack, LintOptions(use_cache=False, portability="off"))
    assert not [d for d in off.diagnostics if d.code in {"EP407", "EP316", "EP317", "EP318", "EP319"}]
    strict = lint_pack(pack, LintOptions(use_cache=False, portability="error"))
    assert [d.code for d in strict.errors] and all(d.code == "EP407" for d in strict.errors)
