"""Compute-lowered fullscreen passes: what is lowered, what is refused, and identical pixels on llvmpipe."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

TESTS = Path(__file__).resolve().parent
PACKS = TESTS / "runtime_packs"
SIZE = (64, 36)
# Compute and fragment runs agree to one step of the 8-bit output per channel: the screen
# coordinate is computed, not interpolated, so a linear sample may round the other way.
PIXEL_TOLERANCE = 1

VS = """#version 330 core
in vec3 vaPosition;
in vec2 vaUV0;
out vec2 uv;
void main() {
    uv = vaUV0;
    gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0);
}
"""

FS = """#version 330 core
uniform sampler2D colortex1;
in vec2 uv;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;
void main() {
    color = vec4(texture(colortex1, uv).rg, gl_FragCoord.x / 64.0, 1.0);
}
"""


# -- the vertex check -------------------------------------------------------------------------------

_MAIN = "void main() {{ {} }}"
_DECL = "#version 330 core\nin vec3 vaPosition;\nin vec2 vaUV0;\nuniform mat4 projectionMatrix;\nuniform mat4 modelViewMatrix;\n"
_POS = "gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0);"

VERTEX_ACCEPTED = [
    ("plain", _DECL + "out vec2 uv;\n" + _MAIN.format("uv = vaUV0; " + _POS), {"uv": "vec2"}),
    ("position-xy", _DECL + "out vec2 uv;\n" + _MAIN.format("uv = vaPosition.xy; " + _POS), {"uv": "vec2"}),
    ("position-vec3", _DECL + "out vec3 p;\n" + _MAIN.format("p = vaPosition; " + _POS), {"p": "vec3"}),
    ("integer-literals", _DECL + "out vec2 uv;\n" + _MAIN.format("uv = vaUV0; gl_Position = vec4(vaPosition.xy * 2 - 1, 0, 1);"),
     {"uv": "vec2"}),
    ("matrices", _DECL + "out vec2 uv;\n"
     + _MAIN.format("uv = vaUV0; gl_Position = projectionMatrix * modelViewMatrix * vec4(vaPosition, 1.0);"), {"uv": "vec2"}),
    ("helper-function", _DECL + "out vec2 uv;\nvec4 fullscreen() { return vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0); }\n"
     + _MAIN.format("gl_Position = fullscreen(); uv = vaUV0;"), {"uv": "vec2"}),
    ("comments-and-no-outputs", _DECL + "// out vec4 unused;\n" + _MAIN.format("/* only */ " + _POS), {}),
    ("compatibility-names", "#version 330 compatibility\nout vec2 uv;\n"
     + _MAIN.format("uv = gl_MultiTexCoord0.xy; gl_Position = vec4(gl_Vertex.xy * 2.0 - 1.0, 0.0, 1.0);"), {"uv": "vec2"}),
]

VERTEX_REFUSED = [
    ("scaled-uv", _DECL + "out vec2 uv;\n" + _MAIN.format("uv = vaUV0 * 0.5; " + _POS)),
    ("half-screen", _DECL + "out vec2 uv;\n" + _MAIN.format("uv = vaUV0; gl_Position = vec4(vaPosition.xy - 1.0, 0.0, 1.0);")),
    ("extra-statement", _DECL + "out vec2 uv;\n" + _MAIN.format("vec2 t = vaUV0; uv = t; " + _POS)),
    ("unassigned-output", _DECL + "out vec2 uv;\nout vec3 n;\n" + _MAIN.format("uv = vaUV0; " + _POS)),
    ("flat-output", _DECL + "flat out vec2 uv;\n" + _MAIN.format("uv = vaUV0; " + _POS)),
    ("interface-block", _DECL + "out Data { vec2 uv; } vd;\n" + _MAIN.format("vd.uv = vaUV0; " + _POS)),
    ("control-flow", _DECL + "out vec2 uv;\n" + _MAIN.format("uv = vaUV0; if (uv.x > 0.5) { uv = vec2(0.0); } " + _POS)),
    ("no-position", _DECL + "out vec2 uv;\n" + _MAIN.format("uv = vaUV0;")),
    ("macro-renames-input", "#define vaUV0 (vaPosition.yx)\n" + _DECL + "out vec2 uv;\n" + _MAIN.format("uv = vaUV0; " + _POS)),
    ("compound-assignment", _DECL + "out vec2 uv;\n" + _MAIN.format("uv = vaUV0; uv += 0.1; " + _POS)),
    ("helper-with-offset", _DECL + "out vec2 uv;\nvec4 f() { return vec4(vaPosition.xy * 2.0 - 0.5, 0.0, 1.0); }\n"
     + _MAIN.format("gl_Position = f(); uv = vaUV0;")),
]


@pytest.mark.parametrize("text, expected", [c[1:] for c in VERTEX_ACCEPTED], ids=[c[0] for c in VERTEX_ACCEPTED])
def test_passthrough_vertex_shaders(text, expected):
    from enigma_runtime.lowering import passthrough_varyings

    assert passthrough_varyings(text) == expected


@pytest.mark.parametrize("text", [c[1] for c in VERTEX_REFUSED], ids=[c[0] for c in VERTEX_REFUSED])
def test_other_vertex_shaders_are_refused(text):
    from enigma_runtime.lowering import passthrough_varyings

    assert passthrough_varyings(text) is None


# -- the fragment rewrite ---------------------------------------------------------------------------

REFUSED = [
    ("discard", FS.replace("color = ", "if (uv.x > 0.5) discard;\n    color = "), ["RGBA8"], {}, "`discard`"),
    ("dFdx", FS.replace("gl_FragCoord.x / 64.0", "dFdx(uv.x)"), ["RGBA8"], {}, "`dFdx`"),
    ("fwidth-in-macro", FS.replace("void main", "#define EDGE(x) fwidth(x)\nvoid main"), ["RGBA8"], {}, "`fwidth`"),
    ("gl_FragData", FS.replace("layout(location = 0) out vec4 color;\n", "").replace("color =", "gl_FragData[0] ="),
     ["RGBA8"], {}, "`gl_FragData`"),
    ("gl_FragDepth", FS.replace("color = ", "gl_FragDepth = 0.5;\n    color = "), ["RGBA8"], {}, "`gl_FragDepth`"),
    ("front-facing", FS.replace("gl_FragCoord.x", "float(gl_FrontFacing)"), ["RGBA8"], {}, "`gl_FrontFacing`"),
    ("rgb-target", FS, ["RGB16F"], {}, "`RGB16F`"),
    ("rgb8-target", FS, ["RGB8"], {}, "`RGB8`"),
    ("int-output-float-target", FS.replace("out vec4 color", "out ivec4 color").replace(
        "color = vec4(texture(colortex1, uv).rg, gl_FragCoord.x / 64.0, 1.0)", "color = ivec4(1)"), ["RGBA8"], {}, "rgba8"),
    ("unknown-varying", FS.replace("in vec2 uv;", "in vec2 uv;\nin vec3 normal;"), ["RGBA8"], {}, "`normal`"),
    ("interface-block", FS.replace("in vec2 uv;", "in Data { vec2 uv; } vd;").replace("uv)", "vd.uv)"),
     ["RGBA8"], {}, "interface block"),
    ("early-tests", FS.replace("in vec2 uv;", "in vec2 uv;\nlayout(early_fragment_tests) in;"), ["RGBA8"], {}, "declares"),
    ("mipmapped-implicit-lod", FS, ["RGBA8"], {"mipmapped": {"colortex1"}}, "mipmapped `colortex1`"),
    ("mipmapped-through-parameter", FS.replace("void main", "vec4 get(sampler2D s, vec2 p) { return texture(s, p); }\nvoid main")
     .replace("texture(colortex1, uv)", "get(colortex1, uv)"), ["RGBA8"], {"mipmapped": {"colortex1"}}, "as `s` in `get`"),
    ("parameter-from-expression", FS.replace("void main", "vec4 get(sampler2D s, vec2 p) { return texture(s, p); }\nvoid main")
     .replace("texture(colortex1, uv)", "get(true ? colortex1 : colortex1, uv)"), ["RGBA8"], {"mipmapped": {"colortex1"}}, "on `s`"),
    ("parameter-overloaded", FS.replace("void main", "vec4 get(sampler2D s, vec2 p) { return texture(s, p); }\n"
     "vec4 get(sampler2D s, float p) { return texture(s, vec2(p)); }\nvoid main")
     .replace("texture(colortex1, uv)", "get(colortex1, uv)"), ["RGBA8"], {"mipmapped": {"colortex1"}}, "on `s`"),
    ("lod-on-scaled-coordinate", FS.replace("texture(colortex1, uv)", "texture(colortex1, uv * 0.5)"), ["RGBA8"],
     {"mipmapped": {"colortex1"}, "lods": {"colortex1": 0.0}}, "mipmapped `colortex1`"),
    ("lod-with-bias", FS.replace("texture(colortex1, uv)", "texture(colortex1, uv, 1.0)"), ["RGBA8"],
     {"mipmapped": {"colortex1"}, "lods": {"colortex1": 0.0}}, "mipmapped `colortex1`"),
    ("lod-unknown", FS, ["RGBA8"], {"mipmapped": {"colortex1"}, "lods": {}}, "mipmapped `colortex1`"),
    ("two-unannotated", FS.replace("layout(location = 0) out vec4 color;", "out vec4 color;\nout vec4 other;"),
     ["RGBA8", "RGBA8"], {}, "several outputs"),
    ("vertex-not-passthrough", FS, ["RGBA8"], {"vertex": VS.replace("uv = vaUV0;", "uv = vaUV0 * 2.0;")}, "vertex shader"),
    ("no-version", FS.replace("#version 330 core\n", ""), ["RGBA8"], {}, "`#version`"),
]


@pytest.mark.parametrize("fragment, attachments, extra, reason", [c[1:] for c in REFUSED], ids=[c[0] for c in REFUSED])
def test_lowering_refuses(fragment, attachments, extra, reason):
    from enigma_runtime.lowering import explain_lowering, lower_fragment

    vertex = extra.get("vertex", VS)
    mipmapped = extra.get("mipmapped", ())
    lods = extra.get("lods")
    result = explain_lowering(fragment, vertex, attachments, mipmapped=mipmapped, lods=lods)
    assert result.source is None
    assert reason in result.reason
    assert lower_fragment(fragment, vertex, attachments, mipmapped=mipmapped, lods=lods) is None


_GET = "vec4 get(sampler2D s, vec2 p) { return texture(s, p); }\n"
# Mipmapped samplers that are still safe: through a parameter no call fills with them, or on the
# pass-through screen coordinate with a known level of detail.
MIP_ACCEPTED = [
    ("parameter-bound-elsewhere", FS.replace("uniform sampler2D colortex1;", "uniform sampler2D colortex1;\nuniform sampler2D colortex2;")
     .replace("void main", _GET + "void main").replace("texture(colortex1, uv)", "textureLod(colortex1, uv, 0.0) + get(colortex2, uv)"),
     {"colortex1"}, None, None),
    ("parameter-never-called", FS.replace("void main", _GET + "void main")
     .replace("texture(colortex1, uv)", "texelFetch(colortex1, ivec2(0), 0)"), {"colortex1"}, None, None),
    ("parameter-through-two-functions", FS.replace("uniform sampler2D colortex1;", "uniform sampler2D colortex1;\nuniform sampler2D colortex2;")
     .replace("void main", _GET + "vec4 twice(sampler2D t) { return get(t, vec2(0.5)); }\nvoid main")
     .replace("texture(colortex1, uv)", "twice(colortex2)"), {"colortex1"}, None, None),
    ("explicit-lod", FS, {"colortex1"}, {"colortex1": 2.0}, "textureLod(colortex1, uv, 2.0)"),
    ("explicit-lod-swizzle", FS.replace("texture(colortex1, uv)", "texture( colortex1 , uv.st )"), {"colortex1"},
     {"colortex1": -1.0}, "textureLod( colortex1 , uv.st , -1.0)"),
]


@pytest.mark.parametrize("fragment, mipmapped, lods, expected", [c[1:] for c in MIP_ACCEPTED], ids=[c[0] for c in MIP_ACCEPTED])
def test_mipmapped_samplers_that_stay_lowerable(fragment, mipmapped, lods, expected):
    from enigma_runtime.lowering import explain_lowering

    result = explain_lowering(fragment, VS, ["RGBA8"], mipmapped=mipmapped, lods=lods)
    assert result.source is not None, result.reason
    if expected:
        assert expected in result.source
    # Line for line: the rewrite keeps every line where it was, the entry point comes after.
    lines = result.source.splitlines()
    assert lines.index(next(ln for ln in lines if ln.startswith("// enigma-pack: compute entry"))) == len(fragment.splitlines())


ACCEPTED = [
    ("plain", FS, ["RGBA16F"], {}),
    ("mipmapped-explicit-lod", FS.replace("texture(colortex1, uv)", "textureLod(colortex1, uv, 2.0)"), ["RGBA8"],
     {"mipmapped": {"colortex1"}}),
    ("mipmapped-other-sampler", FS.replace("uniform sampler2D colortex1;", "uniform sampler2D colortex1;\nuniform sampler2D colortex2;")
     .replace("gl_FragCoord.x / 64.0", "textureLod(colortex2, uv, 3.0).r"), ["RGBA8"], {"mipmapped": {"colortex2"}}),
    ("single-unannotated", FS.replace("layout(location = 0) out vec4 color;", "out vec4 color;"), ["RGBA8"], {}),
    ("outcolor-names", FS.replace("layout(location = 0) out vec4 color;", "out vec4 outColor1;\nout vec4 outColor0;")
     .replace("color = ", "outColor1 = vec4(1.0);\n    outColor0 = "), ["RGBA8", "R32F"], {}),
    ("discard-word-in-comment", FS.replace("void main", "// never discard here\nvoid main"), ["RGBA8"], {}),
    ("output-beyond-attachments", FS.replace("layout(location = 0) out vec4 color;",
                                             "layout(location = 0) out vec4 color;\nlayout(location = 3) out vec4 extra;"),
     ["RGBA8"], {}),
    ("dropped-slot", FS, [None], {}),
    ("float-outputs", FS.replace("out vec4 color", "out float color").replace(
        "color = vec4(texture(colortex1, uv).rg, gl_FragCoord.x / 64.0, 1.0)", "color = uv.x"), ["R32F"], {}),
    ("uint-output", FS.replace("out vec4 color", "out uint color").replace(
        "color = vec4(texture(colortex1, uv).rg, gl_FragCoord.x / 64.0, 1.0)", "color = uint(gl_FragCoord.x)"), ["R32UI"], {}),
    ("already-430", FS.replace("#version 330 core", "#version 450 core"), ["RGBA8"], {}),
]


@pytest.mark.parametrize("fragment, attachments, extra", [c[1:] for c in ACCEPTED], ids=[c[0] for c in ACCEPTED])
def test_lowering_keeps_every_line(fragment, attachments, extra):
    from enigma_runtime.lowering import explain_lowering

    result = explain_lowering(fragment, VS, attachments, mipmapped=extra.get("mipmapped", ()))
    assert result.source is not None, result.reason
    original = fragment.splitlines()
    lowered = result.source.splitlines()
    version = int(re.match(r"#version (\d+)", original[0]).group(1))
    assert lowered[0].startswith(f"#version {max(version, 430)}")
    # Every line keeps its number: a driver error on line N of the lowered text is line N of the
    # program the source map describes.
    for n, (before, after) in enumerate(zip(original[1:], lowered[1 : len(original)]), start=2):
        if before.strip() in ("in vec2 uv;",) or " out " in f" {before}" or "gl_FragCoord" in before or "main" in before:
            assert after.strip(), f"line {n} emptied"
        else:
            assert after == before, f"line {n} changed"
    assert "void main()" in "\n".join(lowered[len(original):])
    written = [i for i, image in enumerate(result.outputs) if image is not None]
    assert written == [i for i, a in enumerate(attachments) if a is not None]


def test_resolve_mode():
    from enigma_runtime.lowering import resolve_mode

    class Ctx:
        def __init__(self, vendor, renderer):
            self.info = {"GL_VENDOR": vendor, "GL_RENDERER": renderer}

    nvidia = Ctx("NVIDIA Corporation", "NVIDIA H100 80GB HBM3/PCIe/SSE2")
    mesa = Ctx("Mesa", "llvmpipe (LLVM 15.0.6, 256 bits)")
    assert (resolve_mode(nvidia, "auto"), resolve_mode(mesa, "auto")) == ("compute", "fragment")
    assert (resolve_mode(mesa, "compute"), resolve_mode(nvidia, "fragment")) == ("compute", "fragment")
    with pytest.raises(ValueError):
        resolve_mode(mesa, "vulkan")


# -- GL ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def scene():
    from enigma_runtime.scene import load_scene

    s = load_scene(None)
    return dataclasses.replace(s, camera=dataclasses.replace(s.camera, yaw=0.0, pitch=0.0), time_ticks=6000)


class _Region:
    def __init__(self, lo, hi, count):
        self.bounds_min, self.bounds_max = np.array(lo, np.float32), np.array(hi, np.float32)
        self.first, self.count = 0, count


class _Floor:
    """One quad below the camera, so geometry passes leave something for the composites to read."""

    def __init__(self, camera):
        from enigma_runtime.mesh import VERTEX_DTYPE

        corners = [(-50, -1, 0.2), (-50, -1, 60), (50, -1, 60), (50, -1, 0.2)]
        v = np.zeros(4, VERTEX_DTYPE)
        v["vaPosition"] = corners
        v["vaColor"] = (0.2, 0.6, 0.4, 1.0)
        v["vaNormal"] = (0.0, 1.0, 0.0)
        v["vaUV0"] = [(0, 0), (0, 1), (1, 1), (1, 0)]
        v["vaUV2"] = (0, 240)
        self.vertices = v
        self.indices = np.array([0, 1, 2, 0, 2, 3], np.uint32)
        c = np.asarray(corners, np.float32)
        self.regions = [_Region(c.min(0), c.max(0), 6)]
        self.origin = camera.position


def _fixture_packs() -> list[str]:
    return sorted(p.name for p in PACKS.iterdir() if (p / "shaders").is_dir() and not p.name.startswith("broken"))


def _render_both(gl, manifest, root, scene, frames=2):
    from enigma_runtime.pipeline import Pipeline

    out = {}
    atlas = np.full((4, 4, 4), 255, np.uint8)
    for mode in ("fragment", "compute"):
        pipe = Pipeline.from_manifest(manifest, root, gl, SIZE, fullscreen=mode)
        meshes = {"terrain_solid": _Floor(scene.camera)}
        images = [pipe.render(scene, meshes=meshes, atlas=atlas) for _ in range(frames)]
        out[mode] = (images, pipe.lowering_report(), sorted(d.code for d in pipe.diagnostics.sorted()), pipe)
    return out


@pytest.mark.gl
@pytest.mark.parametrize("name", _fixture_packs())
def test_compute_and_fragment_render_the_same_pixels(gl, built, scene, name):
    manifest, root = built(name)
    if not any(p.get("kind") == "fullscreen" for p in manifest["passes"]):
        pytest.skip("no fullscreen pass")
    runs = _render_both(gl, manifest, root, scene)
    try:
        fragment_images, fragment_report, fragment_codes, _ = runs["fragment"]
        compute_images, compute_report, compute_codes, _ = runs["compute"]
        assert all(e.mode == "fragment" for e in fragment_report)
        # Not vacuous: every pack's final pass (the engine's or its own) is lowered at least.
        assert any(e.mode == "compute" for e in compute_report), compute_report
        for frame, (a, b) in enumerate(zip(fragment_images, compute_images)):
            diff = np.abs(a.astype(int) - b.astype(int))
            assert diff.max() <= PIXEL_TOLERANCE, f"frame {frame}: {int((diff > PIXEL_TOLERANCE).sum())} channels differ"
        assert fragment_codes == compute_codes
    finally:
        for *_rest, pipe in runs.values():
            pipe.release()


# Targets written by lowered passes, compared directly (float formats: to float32 rounding).
TARGETS = [
    ("lower_formats", ["colortex1", "colortex2", "colortex3", "colortex4", "colortex5"]),
    ("lower_sizes", ["colortex1", "colortex2"]),
]


@pytest.mark.gl
@pytest.mark.parametrize("name, targets", TARGETS, ids=[c[0] for c in TARGETS])
def test_lowered_targets_hold_the_same_values(gl, built, scene, name, targets):
    manifest, root = built(name)
    runs = _render_both(gl, manifest, root, scene, frames=1)
    try:
        report = {e.pass_id: e for e in runs["compute"][1]}
        assert all(e.mode == "compute" for e in report.values()), report
        last_side = {}
        for spec in manifest["passes"]:
            for a in spec.get("attachments") or []:
                last_side[a["target"]] = a["side"]
        for target in targets:
            side = last_side[target]
            a = runs["fragment"][3].read_target(target, side)
            b = runs["compute"][3].read_target(target, side)
            assert a.shape == b.shape
            assert np.allclose(a, b, rtol=1e-6, atol=1e-6), (target, float(np.abs(a - b).max()))
            assert np.abs(a).max() > 0, f"{target} was never written"
    finally:
        for *_rest, pipe in runs.values():
            pipe.release()


@pytest.mark.gl
def test_dropped_outputs_warn_the_same_way(gl, built, scene):
    manifest, root = built("lower_sizes")
    runs = _render_both(gl, manifest, root, scene, frames=1)
    try:
        assert "EP434" in runs["compute"][2] and runs["compute"][2] == runs["fragment"][2]
        half = runs["compute"][3].read_target("colortex2", "main")
        assert half.shape[:2] == (SIZE[1] // 2, SIZE[0] // 2)
    finally:
        for *_rest, pipe in runs.values():
            pipe.release()


@pytest.mark.gl
def test_derivatives_discard_and_blending_are_not_lowered(gl, built, scene):
    manifest, root = built("lower_refused")
    eligible = {p["id"]: p["compute_eligible"] for p in manifest["passes"] if p["kind"] == "fullscreen"}
    assert eligible == {"composite": False, "composite1": False, "composite2": False, "composite3": True, "final": True}
    runs = _render_both(gl, manifest, root, scene, frames=1)
    try:
        report = {e.pass_id: e for e in runs["compute"][1]}
        assert {k: e.mode for k, e in report.items()} == {
            "composite": "fragment", "composite1": "fragment", "composite2": "fragment",
            "composite3": "compute", "final": "compute"}
        assert all(report[k].reason for k in ("composite", "composite1", "composite2"))
        image = runs["compute"][0][0]
        assert np.abs(image.astype(int) - runs["fragment"][0][0].astype(int)).max() <= PIXEL_TOLERANCE
        # The passes really ran as written: dFdx gives one texel per pixel; discard kept the clear
        # colour on the right half (red); half-transparent green blended over black (green).
        side = next(a["side"] for p in manifest["passes"] if p["id"] == "composite" for a in p["attachments"])
        slope = runs["compute"][3].read_target("colortex1", side)
        assert np.allclose(slope[..., :2], 1.0, atol=0.02)
        row = image[SIZE[1] // 2]
        assert (row[: SIZE[0] // 2, 0] == 255).all() and (row[SIZE[0] // 2 :, 0] == 0).all()
        assert (np.abs(row[:, 1].astype(int) - 128) <= 1).all()
    finally:
        for *_rest, pipe in runs.values():
            pipe.release()


@pytest.mark.gl
def test_rgb_targets_stay_fragment(gl, built, scene):
    from enigma_runtime.pipeline import Pipeline

    manifest, root = built("mip_filters")
    pipe = Pipeline.from_manifest(manifest, root, gl, SIZE, fullscreen="compute")
    report = {e.pass_id: e for e in pipe.lowering_report()}
    layout = pipe.targets.specs["colortex5"].layout
    if layout.components == 3:
        assert report["composite"].mode == "fragment" and "RGB8" in report["composite"].reason
    else:  # a driver that cannot render RGB8 pads it to RGBA8, which images can hold
        assert report["composite"].mode == "compute"
    pipe.release()


@pytest.mark.gl
def test_fragment_and_auto_modes_lower_nothing_on_llvmpipe(gl, built):
    from enigma_runtime.pipeline import Pipeline

    manifest, root = built("pingpong")
    if "llvmpipe" not in gl.info.get("GL_RENDERER", "").lower():
        pytest.skip("auto lowers on this driver")
    for mode in ("fragment", "auto"):
        pipe = Pipeline.from_manifest(manifest, root, gl, SIZE, fullscreen=mode)
        assert {e.mode for e in pipe.lowering_report()} == {"fragment"}
        pipe.release()
    with pytest.raises(ValueError):
        Pipeline.from_manifest(manifest, root, gl, SIZE, fullscreen="always")


def _stage_text(root: Path, record: dict) -> str:
    from enigma_pack.core.glsl.prepare import prepare_text

    return prepare_text((root / record["path"]).read_text(encoding="utf-8"))


@pytest.mark.gl
@pytest.mark.parametrize("name", _fixture_packs())
def test_lowered_sources_compile_on_the_driver(gl, built, name):
    """Straight from the manifest, outside the pipeline: every program the lowering accepts compiles."""
    from enigma_runtime.formats import layout_for
    from enigma_runtime.lowering import lower_fragment

    manifest, root = built(name)
    compiled = 0
    for spec in manifest["passes"]:
        if spec.get("kind") != "fullscreen" or not spec.get("compute_eligible"):
            continue
        stages = manifest["programs"][spec["program"]]["stages"]
        formats = ["RGBA8"] if spec["group"] == "final" else [
            layout_for(manifest["targets"][a["target"]]["format"]) for a in spec["attachments"]]
        source = lower_fragment(_stage_text(root, stages["fragment"]), _stage_text(root, stages["vertex"]), formats)
        if source is None:
            continue
        program = gl.compute_shader(source)
        assert "enigma_LoweredSize" in program
        program.release()
        compiled += 1
    assert compiled >= 1


@pytest.mark.gl
def test_driver_errors_keep_their_line(gl):
    import moderngl

    broken = FS.replace("color = vec4(", "color = vec3(1.0) + vec4(")
    line = next(i for i, text in enumerate(broken.splitlines(), start=1) if "vec3(1.0)" in text)
    source = explain_source(broken)
    with pytest.raises(moderngl.Error) as info:
        gl.compute_shader(source)
    from enigma_pack.core.driverlog import parse_log

    # Mesa writes `0:7(23): error: ...`, NVIDIA `0(7) : error C7011: ...`.
    lines = {e.line for e in parse_log(str(info.value)) if e.severity == "error"}
    assert line in lines, str(info.value)


def explain_source(fragment: str) -> str:
    from enigma_runtime.lowering import explain_lowering

    result = explain_lowering(fragment, VS, ["RGBA8"])
    assert result.source is not None, result.reason
    return result.source


@pytest.mark.gl
def test_implicit_lod_is_refused_only_while_levels_exist(gl, built):
    from enigma_runtime.pipeline import Pipeline

    manifest, root = built("lower_mip_order")
    assert [p["id"] for p in manifest["passes"] if p.get("mipmaps")] == ["composite2"]
    pipe = Pipeline.from_manifest(manifest, root, gl, SIZE, fullscreen="compute")
    report = {e.pass_id: e for e in pipe.lowering_report()}
    pipe.release()
    assert {k: e.mode for k, e in report.items()} == {
        "composite": "compute", "composite1": "compute", "composite2": "fragment", "composite3": "compute",
        "final": "compute"}
    assert "mipmapped `colortex1`" in report["composite2"].reason
