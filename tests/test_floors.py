"""Per-pass floors (runtime/floors.py): the bytes each pass moves, the copy bandwidth they are read
against, and the floor table and JSON of `enigma-pack bench`."""

from __future__ import annotations

import json
import math

import pytest

# Bytes per texel of the formats the fixture uses, written out independently of the runtime.
BYTES = {"RGBA8": 4, "RGBA16F": 8, "RGBA16": 8, "RGBA32F": 16, "RG16F": 4, "R32F": 4}


@pytest.mark.gl
def test_pass_bytes_count_reads_and_writes_at_each_targets_size(gl, built, scene):
    from enigma_runtime.floors import pass_bytes
    from enigma_runtime.pipeline import Pipeline

    manifest, root = built("lower_mip_lod")
    size = (64, 36)
    pipe = Pipeline.from_manifest(manifest, root, gl, size)
    try:
        pipe.render(scene, read="none")
        moved = pass_bytes(pipe)
    finally:
        pipe.release()
    fmt = {name: BYTES[t["format"]] for name, t in manifest["targets"].items() if name.startswith("colortex")}
    w, h = size
    # composite writes colortex1 at four times the screen and samples nothing.
    assert moved["composite"] == (4 * w) * (4 * h) * fmt["colortex1"]
    # composite1 writes colortex2; composite2 writes colortex0, sampling colortex1 (level 0) and colortex2.
    assert moved["composite1"] == w * h * fmt["colortex2"]
    assert moved["composite2"] == w * h * fmt["colortex0"] + (4 * w) * (4 * h) * fmt["colortex1"] + w * h * fmt["colortex2"]
    # The final pass writes the RGBA8 output and reads colortex0.
    assert moved["final"] == w * h * 4 + w * h * fmt["colortex0"]
    # Geometry passes have no floor.
    assert not any(p.get("kind") == "geometry" and p["id"] in moved for p in manifest["passes"])


@pytest.mark.gl
def test_copy_bandwidth_is_measured_on_the_driver(gl):
    from enigma_runtime.floors import copy_bandwidth
    from enigma_runtime.timing import timing_method_for

    gbps = copy_bandwidth(gl, (160, 90), timing_method_for(gl), repeat=3)
    assert gbps is not None and math.isfinite(gbps) and gbps > 0.01


@pytest.mark.gl
def test_bench_prints_each_pass_against_its_floor(make_pack, runner, tmp_path):
    from enigma_pack.cli import main

    vsh = ("#version 330 core\nin vec3 vaPosition;\nin vec2 vaUV0;\nout vec2 texcoord;\n"
           "void main() { gl_Position = vec4(vaPosition * 2.0 - 1.0, 1.0); texcoord = vaUV0; }\n")
    fsh = ("#version 330 core\nin vec2 texcoord;\n/* RENDERTARGETS: 0 */\nlayout(location = 0) out vec4 c;\n"
           "void main() { c = vec4(texcoord, 0.0, 1.0); }\n")
    pack = make_pack({"shaders/composite.vsh": vsh, "shaders/composite.fsh": fsh})
    js = tmp_path / "b.json"
    r = runner.invoke(main, ["bench", str(pack), "--size", "32x18", "--frames", "1", "--warmup", "0",
                             "--plot", str(tmp_path / "b.png"), "--json", str(js)])
    assert r.exit_code == 0, r.output
    assert "Passes against their floor" in r.output
    data = json.loads(js.read_text())
    assert data["copy_gbps"] > 0
    case = data["cases"][0]
    assert case["pass_bytes"]["composite"] >= 32 * 18 * 4
    assert set(case["pass_bytes"]) <= set(case["passes"])
