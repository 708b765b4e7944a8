"""Skipped per-frame clears (runtime/clears.py): which sides are skipped, why the others are kept,
and that skipping changes no pixel — of the final image, over several frames, on every fixture
pack and EnigmaDefault's showcase shots."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load
from enigma_pack.resolve.resolver import Selection

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent
SIZE = (48, 27)

VSH = """#version 330 core
in vec3 vaPosition;
in vec2 vaUV0;
out vec2 texcoord;
void main() {
    texcoord = vaUV0;
    gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0);
}
"""


def _fsh(body: str, targets: str = "4", outputs: str = "layout(location = 0) out vec4 outColor;",
         samplers: str = "uniform sampler2D colortex4;") -> str:
    return f"""#version 330 core
{samplers}
in vec2 texcoord;
/* RENDERTARGETS: {targets} */
{outputs}
void main() {{
    {body}
}}
"""


# composite writes colortex4, composite1 reads it into colortex0 (final presents colortex0).
WRITE = _fsh("outColor = vec4(texcoord, 0.5, 1.0);", samplers="")
READ = _fsh("outColor = texture(colortex4, texcoord);", targets="0")

CASES = [
    # name, composite.fsh, composite.vsh, expected: is colortex4's side skipped, the reason kept
    ("full-write-first", WRITE, VSH, True, None),
    ("discard", WRITE.replace("outColor =", "if (texcoord.x > 0.5) discard;\n    outColor ="), VSH, False,
     "may leave some of its pixels unwritten"),
    ("output-under-ifdef", WRITE.replace("layout(location = 0) out vec4 outColor;",
                                        "#ifdef NEVER\nlayout(location = 0) out vec4 outColor;\n#endif")
     .replace("outColor = vec4(texcoord, 0.5, 1.0);", "#ifdef NEVER\noutColor = vec4(1.0);\n#endif"), VSH, False,
     "may leave some of its pixels unwritten"),
    # It reads the side it does not write (Iris's ping-pong): that side keeps its clear.
    ("reads-before-writing", _fsh("outColor = texture(colortex4, texcoord) + 0.1;"), VSH, False, "samples it"),
    ("vertex-moves-the-triangle", WRITE, VSH.replace("vaPosition.xy * 2.0 - 1.0", "vaPosition.xy - 0.5"), False,
     "may leave some of its pixels unwritten"),
]


def _pack(make_pack, composite_fsh: str, composite_vsh: str, extra: dict | None = None):
    files = {
        "shaders/composite.fsh": composite_fsh,
        "shaders/composite.vsh": composite_vsh,
        "shaders/composite1.fsh": READ,
        "shaders/composite1.vsh": VSH,
    }
    files.update(extra or {})
    return make_pack(files)


def _pipeline(gl, root: Path, out: Path, skip_clears: bool = True, selection: Selection | None = None):
    from enigma_runtime.pipeline import Pipeline

    result = build_pack(root, out, selection or Selection())
    assert result.ok, [d.concise() for d in result.errors]
    return Pipeline.from_manifest(load(out), out, gl, SIZE, skip_clears=skip_clears)


@pytest.mark.gl
@pytest.mark.parametrize("composite, vertex, skipped, reason", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_which_clears_are_skipped(gl, make_pack, tmp_path, composite, vertex, skipped, reason):
    pipe = _pipeline(gl, _pack(make_pack, composite, vertex), tmp_path / "out")
    try:
        plan = pipe.clear_plan
        spec = next(p for p in pipe.passes if p.get("id") == "composite")
        side = (spec.get("reads") or {}).get("colortex4") or spec["attachments"][0]["side"]
        assert ((("colortex4", side) in plan.skipped) == skipped), plan
        if reason:
            assert reason in plan.kept[("colortex4", side)]
        # Never in both lists, and a target a geometry pass would draw into is never skipped here.
        assert not set(plan.skipped) & set(plan.kept)
    finally:
        pipe.release()


@pytest.mark.gl
def test_blending_and_scaled_viewports_keep_the_clear(gl, make_pack, tmp_path):
    blend = _pack(make_pack, WRITE, VSH, {"shaders/shaders.properties": "blend.composite = SRC_ALPHA ONE_MINUS_SRC_ALPHA ONE ZERO\n"})
    pipe = _pipeline(gl, blend, tmp_path / "blend")
    try:
        kept = {k: v for k, v in pipe.clear_plan.kept.items() if k[0] == "colortex4"}
        assert any("blends onto it" in v for v in kept.values()), pipe.clear_plan
    finally:
        pipe.release()
    scaled = make_pack({
        "shaders/composite.fsh": WRITE, "shaders/composite.vsh": VSH,
        "shaders/composite1.fsh": READ, "shaders/composite1.vsh": VSH,
        "shaders/shaders.properties": "scale.composite = 0.5\n"}, name="scaled")
    pipe = _pipeline(gl, scaled, tmp_path / "scaled")
    try:
        side = next(p for p in pipe.passes if p.get("id") == "composite")["attachments"][0]["side"]
        assert "unwritten" in pipe.clear_plan.kept[("colortex4", side)], pipe.clear_plan
    finally:
        pipe.release()


@pytest.mark.gl
def test_observers_see_every_clear(gl, make_pack, tmp_path, monkeypatch, scene):
    from enigma_runtime.targets import RenderTargets

    pipe = _pipeline(gl, _pack(make_pack, WRITE, VSH), tmp_path / "out")
    seen = []
    original = RenderTargets.clear_frame

    def spy(self, skip=()):
        seen.append(frozenset(skip))
        return original(self, skip)

    monkeypatch.setattr(RenderTargets, "clear_frame", spy)

    class Watch:
        def after_pass(self, pipeline, index, spec):
            pass

        def after_frame(self, pipeline):
            pass

    try:
        assert pipe.clear_plan.skipped
        pipe.render(scene)
        pipe.observers.append(Watch())
        pipe.render(scene)
        assert seen == [pipe.clear_plan.skipped, frozenset()]
    finally:
        pipe.release()


def _fixture_packs() -> list[str]:
    packs = TESTS / "runtime_packs"
    return sorted(p.name for p in packs.iterdir() if (p / "shaders").is_dir() and not p.name.startswith("broken"))


def _frames(pipe, scene, n: int = 3):
    return [pipe.render(scene) for _ in range(n)]


@pytest.mark.gl
@pytest.mark.parametrize("name", _fixture_packs())
def test_skipped_clears_change_no_pixel_of_a_fixture_pack(gl, built, scene, name):
    from enigma_runtime.pipeline import Pipeline

    manifest, root = built(name)
    images = {}
    for skip in (True, False):
        pipe = Pipeline.from_manifest(manifest, root, gl, SIZE, skip_clears=skip)
        try:
            images[skip] = _frames(pipe, scene)
        finally:
            pipe.release()
    for frame, (a, b) in enumerate(zip(images[True], images[False])):
        assert np.array_equal(a, b), f"frame {frame}: {int((a != b).sum())} channels differ"


SHOTS = ["showcase_glow_night_bloom", "showcase_noon_water", "showcase_underwater_shafts"]


@pytest.fixture(scope="module")
def default_builds(tmp_path_factory):
    base = tmp_path_factory.mktemp("clears")
    out = {}
    for prof in ("LOW", "HIGH"):
        r = build_pack(REPO / "packs" / "EnigmaDefault", base / prof, Selection(profile=prof))
        assert r.ok
        out[prof] = base / prof
    return out


@pytest.mark.gl
@pytest.mark.parametrize("prof", ["LOW", "HIGH"])
def test_skipped_clears_change_no_pixel_of_enigma_default(gl, default_builds, prof):
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    root = default_builds[prof]
    pipes = {skip: Pipeline.from_manifest(load(root), root, gl, (64, 36), skip_clears=skip) for skip in (True, False)}
    try:
        # Not vacuous: the bloom atlas and the sides the deferred pass overwrites are skipped.
        skipped = pipes[True].clear_plan.skipped
        assert ("colortex4", "alt") in skipped and ("colortex0", "alt") in skipped, skipped
        assert ("colortex0", "main") not in skipped  # the sky and terrain draw into it
        # The depth snapshots are copied whole before anything reads them; depthtex0 is depth-tested.
        assert ("depthtex1", "main") in skipped and ("shadowtex1", "main") in skipped
        assert "depth-tests against it" in pipes[True].clear_plan.kept[("depthtex0", "main")]
        for shot in SHOTS:
            scene = load_scene(shot)
            a, b = _frames(pipes[True], scene, 2), _frames(pipes[False], scene, 2)
            for frame, (x, y) in enumerate(zip(a, b)):
                assert np.array_equal(x, y), f"{shot} frame {frame}: {int((x != y).sum())} channels differ"
    finally:
        for p in pipes.values():
            p.release()


@pytest.mark.gl
@pytest.mark.parametrize("name", ["lower_formats", "shadows", "pingpong", "acc_depth_diff"])
def test_every_clear_method_gives_the_same_pixels(gl, built, scene, name):
    """`glClearTexImage` (colour, integer and depth targets) and a compute clear (image formats;
    depth falls back) against `glClear` on a framebuffer,
    with every clear issued (no skips), over frames whose targets hold the last frame's values."""
    from enigma_runtime.pipeline import Pipeline

    manifest, root = built(name)
    images, targets = {}, {}
    for method in ("framebuffer", "teximage", "compute"):
        pipe = Pipeline.from_manifest(manifest, root, gl, SIZE, skip_clears=False, clear=method)
        try:
            assert pipe.targets.clear_method == method
            images[method] = _frames(pipe, scene)
            targets[method] = {key: pipe.read_target(*key) for key in
                               [(n, s) for (n, s), _t in pipe.targets.allocated_sides()]}
        finally:
            pipe.release()
    for method in ("teximage", "compute"):
        for frame, (a, b) in enumerate(zip(images["framebuffer"], images[method])):
            assert np.array_equal(a, b), f"{method} frame {frame}: {int((a != b).sum())} channels differ"
        assert targets["framebuffer"].keys() == targets[method].keys()
        for key, value in targets["framebuffer"].items():
            assert np.array_equal(value, targets[method][key]), (method, key)


def test_unknown_clear_method_is_refused():
    from enigma_runtime.targets import clear_method_for

    with pytest.raises(ValueError, match="clear must be one of"):
        clear_method_for(None, "compute-ish")
    assert clear_method_for(None, "teximage") == "teximage"


@pytest.mark.gl
def test_every_clear_method_gives_enigma_default_the_same_pixels(gl, default_builds):
    """The fog-coloured colortex0 clear and the shadow maps' white clears, through each method."""
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    root = default_builds["HIGH"]
    scene = load_scene("showcase_underwater_shafts")
    images = {}
    for method in ("framebuffer", "teximage", "compute"):
        pipe = Pipeline.from_manifest(load(root), root, gl, (64, 36), clear=method)
        try:
            images[method] = _frames(pipe, scene, 2)
        finally:
            pipe.release()
    for method in ("teximage", "compute"):
        for frame, (a, b) in enumerate(zip(images["framebuffer"], images[method])):
            assert np.array_equal(a, b), f"{method} frame {frame}: {int((a != b).sum())} channels differ"


def test_auto_clear_method_per_driver():
    from enigma_runtime.targets import clear_method_for

    class Ctx:
        def __init__(self, renderer):
            self.info = {"GL_RENDERER": renderer}

    assert clear_method_for(Ctx("llvmpipe (LLVM 15.0.6, 256 bits)")) == "teximage"
    assert clear_method_for(Ctx("NVIDIA H100 80GB HBM3/PCIe/SSE2")) == "framebuffer"
    assert clear_method_for(Ctx("llvmpipe"), "framebuffer") == "framebuffer"
