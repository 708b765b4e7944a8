"""Only what the scene needs, counted: passes run and skipped (a geometry pass with nothing in view
or no such geometry), draws, terrain regions drawn and culled, clears skipped, targets allocated
and their bytes, shadow-map coverage — in `render --timings` and `bench --json`."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load
from enigma_pack.resolve.resolver import Selection

REPO = Path(__file__).resolve().parent.parent
# Bytes per texel, written out independently of the runtime.
BYTES = {"RGBA8": 4, "RGBA16F": 8, "RG16F": 4, "RGBA16": 8, "RGBA32F": 16, "R32F": 4, "DEPTH_COMPONENT24": 4}


@pytest.fixture(scope="module")
def high(tmp_path_factory):
    out = tmp_path_factory.mktemp("counters") / "HIGH"
    assert build_pack(REPO / "packs" / "EnigmaDefault", out, Selection(profile="HIGH")).ok
    return out


@pytest.fixture(scope="module")
def pipe(gl, high):
    from enigma_runtime.pipeline import Pipeline

    p = Pipeline.from_manifest(load(high), high, gl, (64, 36))
    yield p
    p.release()


def _frame(pipe, name: str, frames: int = 2) -> dict:
    from enigma_runtime.counters import frame_counters
    from enigma_runtime.scene import load_scene

    for _ in range(frames):
        pipe.render(load_scene(name), read="none")
    return frame_counters(pipe, shadow_coverage=True)


@pytest.mark.gl
def test_a_view_with_water_runs_the_water_pass_and_one_without_skips_it(pipe):
    water = _frame(pipe, "showcase_noon_water")
    assert "gbuffers_water" not in water["passes_skipped"]
    assert "gbuffers_water" in pipe.counters.passes_run
    down = _frame(pipe, "extreme_near_plane")  # straight down at one grass block
    assert down["passes_skipped"]["gbuffers_water"] == "nothing of it in view"
    assert "gbuffers_water" not in pipe.counters.passes_run
    # The scene has no weather particles: that pass never runs.
    assert "no `weather` geometry" in water["passes_skipped"]["gbuffers_weather"]
    # Every pass is counted once, run or skipped.
    ids = [p["id"] for p in pipe.passes]
    assert sorted(pipe.counters.passes_run + list(pipe.counters.passes_skipped)) == sorted(ids)
    assert down["regions_drawn"] < water["regions_drawn"]
    assert down["regions_culled"] > water["regions_culled"]


@pytest.mark.gl
def test_regions_draws_clears_and_allocations_add_up(pipe):
    c = _frame(pipe, "showcase_terrain_closeup_ssao")
    geometry = [p for p in pipe.passes if p.get("kind") == "geometry"]
    assert c["draws"] >= 1 and c["passes_run"] == len(pipe.counters.passes_run)
    # Each geometry pass that looked at a region mesh counts each of its regions once, drawn or culled.
    expected_regions = 0
    for p in geometry:
        mesh = pipe.scene_meshes.meshes.get(p.get("geometry", ""))
        regions = getattr(mesh, "regions", None)
        if regions is None or "geometry in the scene" in c["passes_skipped"].get(p["id"], ""):
            continue
        expected_regions += sum(1 for r in regions if int(r.count) > 0)
    assert c["regions_drawn"] + c["regions_culled"] == expected_regions > 0
    assert c["regions_culled"] > 0  # a close-up leaves most of the world out of view
    # A second frame skips the clears the plan allows (the sides exist by then).
    assert c["clears_skipped"] == sum(1 for key in pipe.clear_plan.skipped
                                      if key in dict(pipe.targets.allocated_sides()))
    assert c["clears_skipped"] >= 1
    # Bytes from the manifest's formats and sizes.
    manifest = pipe.manifest
    expected = 0
    for label in c["targets"]:
        name = label.split(".")[0]
        spec = pipe.targets.specs[name]
        fmt = manifest["targets"][name].get("format", "RGBA8")
        expected += spec.size[0] * spec.size[1] * BYTES[fmt]
    assert c["target_bytes"] == expected and c["targets_allocated"] == len(c["targets"])
    assert "shadowtex0" in c["targets"] and 0.0 < c["shadow_texels_covered"] <= 1.0


@pytest.mark.gl
def test_counters_in_bench_json_and_render_timings(runner, tmp_path):
    from enigma_pack.cli import main

    js = tmp_path / "b.json"
    r = runner.invoke(main, ["bench", "--profile", "LOW", "--size", "48x27", "--frames", "1", "--warmup", "0",
                             "--scene", "extreme_near_plane", "--plot", str(tmp_path / "b.png"), "--json", str(js)])
    assert r.exit_code == 0, r.output
    counters = json.loads(js.read_text())["cases"][0]["counters"]
    assert counters["passes_skipped"]["gbuffers_water"] == "nothing of it in view"
    assert counters["target_bytes"] > 0 and counters["draws"] > 0
    r = runner.invoke(main, ["render", "-o", str(tmp_path / "r.png"), "--size", "48x27", "--timings",
                             "--scene", "extreme_near_plane"])
    assert r.exit_code == 0, r.output
    assert "skipped gbuffers_water: nothing of it in view" in r.output
    assert "targets:" in r.output and "MiB" in r.output and "shadow map texels covered" in r.output
