"""Compiling ahead in helper processes (:mod:`enigma_runtime.precompile`): a rehearsal compiles what
the frame needs and changes nothing the frame sees; a render after a helper compiled a pipeline
compiles nothing more; the main process waits for a pass a helper is on and stops helpers it has
passed; a marker keeps helpers from starting twice for one pipeline; the atlas's CPU mip levels are
what the driver would make."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from enigma_runtime.atlas import block_atlas, mip_chain
from enigma_runtime.precompile import _HELPER_MAIN, CompileAhead, _Helper, probe_meshes, rehearsal_order

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_PACK = ROOT / "packs" / "EnigmaDefault"


def _is_llvmpipe(ctx) -> bool:
    return "llvmpipe" in str(ctx.info.get("GL_RENDERER", "")).lower()


# -- the order --------------------------------------------------------------------------------------


def test_rehearsals_go_from_the_last_drawing_pass_to_the_first_dealt_out_to_helpers():
    kinds = ["clear", "geometry", "copy", "geometry", "fullscreen", "compute", "fullscreen", "copy"]
    passes = [{"id": f"p{i}", "kind": k} for i, k in enumerate(kinds)]
    assert rehearsal_order(passes) == [6, 5, 4, 3, 1]
    assert rehearsal_order(passes, 0, 2) == [6, 4, 1]
    assert rehearsal_order(passes, 1, 2) == [5, 3]
    assert rehearsal_order([{"kind": "clear"}, {"kind": "copy"}]) == []


def test_probe_meshes_are_one_triangle_each_that_no_frustum_culls():
    from enigma_runtime.mesh import GEOMETRIES, visible_regions
    from enigma_runtime.scene import load_scene

    meshes = probe_meshes(GEOMETRIES)
    assert set(meshes) == set(GEOMETRIES)
    camera = load_scene(None).camera
    narrow = np.diag([50.0, 50.0, 1.0, 1.0]) @ camera.view_projection(16 / 9)  # a sliver of the view
    for mesh in meshes.values():
        assert mesh.triangle_count == 1
        assert len(visible_regions(mesh, camera.view_projection(16 / 9))) == 1
        assert len(visible_regions(mesh, narrow)) == 1


# -- the atlas's levels -------------------------------------------------------------------------------


def test_the_cpu_mip_chain_refuses_sides_that_are_not_powers_of_two():
    with pytest.raises(ValueError, match="power-of-two"):
        mip_chain(np.zeros((12, 16, 4), np.uint8))
    chain = mip_chain(np.zeros((4, 16, 4), np.uint8))
    assert [c.shape[:2] for c in chain] == [(2, 8), (1, 4), (1, 2), (1, 1)]


@pytest.mark.gl
def test_the_cpu_mip_chain_is_texel_for_texel_what_llvmpipe_generates(gl):
    if not _is_llvmpipe(gl):
        pytest.skip("the CPU chain reproduces llvmpipe's glGenerateMipmap")
    rng = np.random.default_rng(7)
    for image in (np.ascontiguousarray(block_atlas()), rng.integers(0, 256, (32, 8, 4), dtype=np.uint8)):
        h, w = image.shape[:2]
        tex = gl.texture((w, h), 4, image.tobytes())
        tex.build_mipmaps()
        chain = mip_chain(image)
        assert len(chain) == max(w, h).bit_length() - 1
        for level, want in enumerate(chain, start=1):
            got = np.frombuffer(tex.read(level=level), np.uint8).reshape(want.shape)
            assert np.array_equal(got, want), f"level {level} of {w}x{h}"
        tex.release()


# -- rehearsals in one process ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def built_default(tmp_path_factory):
    from enigma_pack.build import build_pack

    out = tmp_path_factory.mktemp("default") / "build"
    assert build_pack(DEFAULT_PACK, out).ok
    return out


@pytest.mark.gl
def test_a_rehearsal_of_every_pass_leaves_the_frame_after_it_as_it_was(gl, built_default):
    from enigma_pack.core.manifest import load
    from enigma_runtime.mesh import GEOMETRIES
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    manifest = load(built_default)
    scene = load_scene(None)
    fresh = Pipeline.from_manifest(manifest, built_default, gl, (64, 36))
    want = fresh.render(scene)
    fresh.release()
    pipe = Pipeline.from_manifest(manifest, built_default, gl, (64, 36))
    meshes = probe_meshes(GEOMETRIES)
    for index in rehearsal_order(pipe.passes):
        pipe.rehearse(scene, index, meshes)
    assert pipe.state.frame == 0
    assert pipe.draw_mode(3) == "full"
    got = pipe.render(scene)
    pipe.release()
    assert want[..., :3].std() > 1.0
    assert np.array_equal(got, want)


# -- a helper, then a render: nothing left to compile ------------------------------------------------------


def _entries(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() and p.name != "index"}


def _env(tmp: Path, mesa: Path) -> dict:
    mesa.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    for name in ("ENIGMA_PACK_NO_CACHE", "MESA_SHADER_CACHE_DISABLE", "MESA_GLSL_CACHE_DIR", "GALLIVM_PERF"):
        env.pop(name, None)
    env.update(MESA_SHADER_CACHE_DIR=str(mesa), ENIGMA_PACK_CACHE=str(tmp / "cache"),
               ENIGMA_PACK_COMPILE_AHEAD="0")
    return env


def _render(env: dict, out: Path) -> np.ndarray:
    r = subprocess.run([sys.executable, "-m", "enigma_pack", "render", str(DEFAULT_PACK), "--size", "64x36",
                        "-o", str(out), "--format", "concise"], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    return np.asarray(Image.open(out).convert("RGBA"))


@pytest.mark.gl
def test_a_render_after_its_helper_ran_compiles_nothing_and_draws_the_same_pixels(gl, built_default, tmp_path):
    if not _is_llvmpipe(gl):
        pytest.skip("compiling ahead is for llvmpipe")
    from enigma_pack.core.manifest import load

    # Without a helper: the render fills an empty driver cache (the count below means something).
    alone = tmp_path / "alone"
    env = _env(alone, alone / "mesa")
    want = _render(env, tmp_path / "alone.png")
    assert len(_entries(alone / "mesa")) > 10
    # The helper alone, to the end, then the same render on its cache.
    ahead = tmp_path / "ahead"
    env = _env(ahead, ahead / "mesa")
    helper = subprocess.run([sys.executable, "-c", _HELPER_MAIN, str(built_default), "--size", "64x36", "--quick"],
                            capture_output=True, text=True, env=env)
    assert helper.returncode == 0, helper.stderr[-3000:]
    order = rehearsal_order(load(built_default)["passes"])
    assert helper.stdout.split() == [w for i in order for w in ("start", str(i), "done", str(i))]
    before = _entries(ahead / "mesa")
    assert before
    got = _render(env, tmp_path / "ahead.png")
    added = _entries(ahead / "mesa") - before
    assert not added, f"the render compiled {len(added)} programs the helper had not"
    assert np.array_equal(got, want)


# -- the main process's side -------------------------------------------------------------------------------


def _fake_helper(script: str) -> _Helper:
    """A process that says what a helper says, one step each time the test writes a line to it."""
    proc = subprocess.Popen([sys.executable, "-c", script], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    return _Helper(proc)


def _step(helper: _Helper) -> None:
    helper.proc.stdin.write("go\n")
    helper.proc.stdin.flush()


def _until(predicate, limit: float = 20.0) -> bool:
    end = time.monotonic() + limit
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.01)
    return False


_SCRIPTED = """
import sys
print('start 5', flush=True)
sys.stdin.readline()
print('done 5', flush=True)
sys.stdin.readline()
print('start 2', flush=True)
sys.stdin.readline()
"""


def test_the_main_process_waits_for_the_pass_a_helper_is_on_and_stops_a_helper_it_has_passed():
    helper = _fake_helper(_SCRIPTED)
    ahead = CompileAhead([helper], None)
    assert _until(lambda: helper.poll() or helper.current == 5)
    ahead.before_pass(3)
    assert ahead.waited == []
    # Let the helper finish pass 5 only once the main process waits for it.
    release = threading.Thread(target=lambda: _until(lambda: ahead.waited == [5]) and _step(helper))
    release.start()
    ahead.before_pass(5)
    release.join()
    assert ahead.waited == [5]
    assert 5 in helper.done and 5 in ahead.helpers_done
    assert helper.proc.poll() is None  # between passes, still useful
    _step(helper)
    assert _until(lambda: helper.poll() or helper.current == 2)
    ahead.before_pass(6)  # the helper went on to pass 2, which the main process has drawn
    assert helper.proc.poll() is not None
    ahead.stop()


def test_a_helper_that_dies_is_not_waited_for():
    helper = _fake_helper("print('start 4', flush=True)\nimport os\nos._exit(3)\n")
    ahead = CompileAhead([helper], None)
    assert _until(lambda: helper.poll() or helper.ended)
    ahead.before_pass(4)
    assert ahead.waited == []
    ahead.stop()
    assert helper.proc.returncode == 3


@pytest.mark.gl
def test_the_second_frame_stops_the_helpers_and_the_marker_keeps_them_from_starting_again(
        gl, built_default, tmp_path, monkeypatch):
    if not _is_llvmpipe(gl):
        pytest.skip("compiling ahead is for llvmpipe")
    from enigma_pack.core.manifest import load

    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("ENIGMA_PACK_NO_CACHE", raising=False)
    monkeypatch.delenv("ENIGMA_PACK_COMPILE_AHEAD", raising=False)
    manifest = load(built_default)
    ahead = CompileAhead.start(gl, built_default, manifest, (64, 36), quick=True, workers=1)
    assert ahead is not None
    helpers = list(ahead._helpers)
    ahead.before_pass(0)
    ahead.before_pass(7)
    ahead.before_pass(0)  # a second frame: everything the first needed is compiled
    assert all(h.proc.poll() is not None for h in helpers)
    assert CompileAhead.start(gl, built_default, manifest, (64, 36), quick=True, workers=1) is None
    # Another size, another setting or a forced start is another matter.
    again = CompileAhead.start(gl, built_default, manifest, (64, 36), quick=True, workers=1, force=True)
    other = CompileAhead.start(gl, built_default, manifest, (64, 36), quick=False, workers=1)
    assert again is not None and other is not None
    again.stop()
    other.stop()


@pytest.mark.gl
def test_no_helpers_without_a_disk_cache_or_a_spare_core(gl, built_default, tmp_path, monkeypatch):
    from enigma_pack.core.manifest import load

    manifest = load(built_default)
    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(tmp_path / "cache"))
    assert CompileAhead.start(gl, built_default, manifest, (64, 36), workers=0) is None
    monkeypatch.setenv("ENIGMA_PACK_COMPILE_AHEAD", "0")
    assert CompileAhead.start(gl, built_default, manifest, (64, 36)) is None
    monkeypatch.delenv("ENIGMA_PACK_COMPILE_AHEAD")
    monkeypatch.setenv("ENIGMA_PACK_NO_CACHE", "1")
    assert CompileAhead.start(gl, built_default, manifest, (64, 36), workers=1) is None


_ORPHAN = r"""
import sys
from pathlib import Path
from enigma_pack.core.manifest import load
from enigma_runtime.context import create_context
from enigma_runtime.precompile import CompileAhead
ctx = create_context(quick=True)
root = Path(sys.argv[1])
ahead = CompileAhead.start(ctx, root, load(root), (64, 36), quick=True, workers=1, force=True)
print(ahead._helpers[0].proc.pid, flush=True)
import os
os._exit(0)
"""


@pytest.mark.gl
def test_helpers_die_with_the_main_process(gl, built_default, tmp_path):
    if not _is_llvmpipe(gl):
        pytest.skip("compiling ahead is for llvmpipe")
    env = _env(tmp_path, tmp_path / "mesa")
    env.pop("ENIGMA_PACK_COMPILE_AHEAD")
    r = subprocess.run([sys.executable, "-c", _ORPHAN, str(built_default)], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    pid = int(r.stdout.split()[0])

    def gone() -> bool:
        try:
            stat = Path(f"/proc/{pid}/stat").read_text()
        except OSError:
            return True
        return stat.rsplit(")", 1)[1].split()[0] == "Z"  # a zombie is dead too

    assert _until(gone)


@pytest.mark.gl
def test_a_helper_holds_small_targets_of_the_same_power_of_two_kind(gl, built_default):
    from enigma_pack.core.manifest import load
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.precompile import PROBE_FACTOR, HelperPipeline, probe_size

    manifest = load(built_default)
    main = Pipeline.from_manifest(manifest, built_default, gl, (320, 180))
    helper = HelperPipeline.from_manifest(manifest, built_default, gl, (320, 180))
    try:
        assert main.targets.specs.keys() == helper.targets.specs.keys()
        for name, spec in main.targets.specs.items():
            small = helper.targets.specs[name].size
            assert small == probe_size(spec.size, PROBE_FACTOR)
            for big, little in zip(spec.size, small):
                assert (big & (big - 1) == 0) == (little & (little - 1) == 0), name
                assert little <= max(3, big)
        shadow = [s for n, s in main.targets.specs.items() if n.startswith("shadowtex")]
        assert shadow and all(helper.targets.specs[s.name].size[0] * PROBE_FACTOR == s.size[0] for s in shadow)
    finally:
        main.release()
        helper.release()
