"""What `bench` measures besides profiles: the converged reference, one option swept, effects
ablated, and the Pareto front and knee of the trade (enigma_pack/app/bench_variants.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from enigma_pack.app.bench import downsample
from enigma_pack.app.bench_variants import (
    Variant,
    ablation_variants,
    converged_variant,
    knee,
    pareto_front,
    parse_sweep,
    sample_options,
    sweep_variants,
)
from enigma_pack.cli import main

OPTIONS = {"strings": {
    "SSAO_SAMPLES": {"allowed": ["4", "8", "12"], "default": "8"},
    "SSR_STEPS": {"allowed": ["8", "32", "16"], "default": "16"},
    "shadowMapResolution": {"allowed": ["1024", "2048", "4096"], "default": "2048"},
    "SHADOW_SOFTNESS": {"allowed": ["0.5", "1.0"], "default": "1.0"},  # not a sample count
    "BLUR_SAMPLES": {"allowed": ["low", "high"], "default": "low"},  # not numeric
    "TAPS_SCALE": {"allowed": ["0.5", "1.5"], "default": "0.5"},  # numeric but not integral
}}


def test_sample_options_are_the_integer_counts_at_their_largest():
    assert sample_options(OPTIONS) == {"SSAO_SAMPLES": "12", "SSR_STEPS": "32", "shadowMapResolution": "4096"}
    ref = converged_variant("ULTRA", OPTIONS, supersample=3, accumulate=4)
    assert ref.label == "converged" and ref.profile == "ULTRA" and ref.role == "reference"
    assert dict(ref.defines) == {"SSAO_SAMPLES": "12", "SSR_STEPS": "32", "shadowMapResolution": "4096"}
    said = ref.describe()
    assert "profile ULTRA" in said and "SSR_STEPS=32" in said and "3x3 supersampled" in said and "4 frames" in said


def test_sweep_and_ablation_variants():
    assert parse_sweep("SSAO_SAMPLES=4,8, 12") == ("SSAO_SAMPLES", ["4", "8", "12"])
    for bad in ("SSAO_SAMPLES", "SSAO_SAMPLES=4", "=4,8", "1X=4,8"):
        with pytest.raises(ValueError):
            parse_sweep(bad)
    sweep = sweep_variants("HIGH", "VL_SAMPLES", ["12", "50"])
    assert [v.label for v in sweep] == ["VL_SAMPLES=12", "VL_SAMPLES=50"]
    assert sweep[1] == Variant("VL_SAMPLES=50", "HIGH", (("VL_SAMPLES", "50"),), role="sweep")
    ablation = ablation_variants(None, ["SSAO", "BLOOM"])
    assert [v.label for v in ablation] == ["default", "-SSAO", "-BLOOM"]
    assert ablation[2].defines == (("BLOOM", "false"),)


def test_pareto_front_and_knee():
    points = [(1.0, 9.0), (2.0, 3.0), (3.0, 3.5), (4.0, 1.5), (9.0, 1.0), (9.5, 1.0)]
    # (3, 3.5) is beaten by (2, 3); (9.5, 1) by (9, 1).
    assert pareto_front(points) == [0, 1, 3, 4]
    assert knee(points, pareto_front(points)) == 1
    assert knee(points[:2], pareto_front(points[:2])) is None
    assert pareto_front([(1.0, 1.0), (1.0, 1.0)]) == [0, 1]  # equal points do not beat each other


def test_downsample_averages_in_linear_light():
    image = np.zeros((2, 4, 4), np.uint8)
    image[:, :2, :3] = 255  # a white 2x2 block, then a black one
    image[..., 3] = 255
    small = downsample(image, 2)
    assert small.shape == (1, 2, 4)
    assert small[0, 0, :3].tolist() == [255, 255, 255] and small[0, 1, :3].tolist() == [0, 0, 0]
    half = np.zeros((2, 2, 4), np.uint8)
    half[0, :, :3] = 255
    half[..., 3] = 255
    # Half white, half black is 50 % linear light: sRGB 188, not the 128 of averaging codes.
    assert abs(int(downsample(half, 2)[0, 0, 0]) - 188) <= 1
    assert downsample(image, 1) is image


VSH = """#version 330 core
in vec3 vaPosition;
in vec2 vaUV0;
out vec2 texcoord;
void main() {
    gl_Position = vec4(vaPosition * 2.0 - 1.0, 1.0);
    texcoord = vaUV0;
}
"""

# A hard-edged disc, sampled RING_SAMPLES times per pixel; GRAIN adds noise that moves every frame.
FSH = """#version 330 core
#define RING_SAMPLES 1 // Samples per pixel of the disc edge [1 2 4 8]
#define GRAIN // Grain that changes every frame
uniform float viewWidth;
uniform float viewHeight;
uniform int frameCounter;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;
void main() {
    vec2 px = 1.0 / vec2(viewWidth, viewHeight);
    float v = 0.0;
    for (int i = 0; i < RING_SAMPLES; i++) {
        float a = 6.2831853 * (float(i) + 0.5) / float(RING_SAMPLES);
        vec2 p = texcoord + (RING_SAMPLES > 1 ? 0.35 * vec2(cos(a), sin(a)) * px : vec2(0.0));
        v += length(p - 0.5) < 0.3 ? 1.0 : 0.0;
    }
    v /= float(RING_SAMPLES);
#ifdef GRAIN
    v = 0.97 * v + 0.03 * fract(sin(dot(gl_FragCoord.xy + float(frameCounter), vec2(12.9898, 78.233))) * 43758.5453);
#endif
    color = vec4(vec3(v), 1.0);
}
"""

PROPS = "profile.LOW = RING_SAMPLES=1\nprofile.HIGH = RING_SAMPLES=4\n"


@pytest.fixture
def disc(make_pack):
    return make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": FSH, "shaders/shaders.properties": PROPS})


def _bench(runner, pack, tmp_path, *args):
    js = tmp_path / "b.json"
    r = runner.invoke(main, ["bench", str(pack), "--size", "40x24", "--frames", "1", "--warmup", "0",
                             "--plot", str(tmp_path / "b.png"), "--json", str(js), *args])
    assert r.exit_code == 0, r.output
    return r.output, json.loads(js.read_text())


@pytest.mark.gl
def test_converged_reference_gives_every_profile_an_error(disc, runner, tmp_path):
    out, data = _bench(runner, disc, tmp_path, "--reference", "converged", "--images", str(tmp_path / "img"))
    assert data["reference"] == "converged"
    made = data["reference_made"]
    # The profile asking for the most samples, every sample option at its largest, supersampled,
    # and accumulated because GRAIN moves every frame.
    assert "profile HIGH" in made and "RING_SAMPLES=8" in made and "2x2 supersampled" in made
    assert "8 frames accumulated" in made
    assert "reference: converged" in out
    profiles = {p["profile"]: p for p in data["profiles"]}
    assert set(profiles) == {"LOW", "HIGH"}  # the reference is not one of the measured variants
    assert profiles["HIGH"]["flip"] > 0 and profiles["HIGH"]["mean_error"] > 0  # the costliest has an error too
    # The fastest variant is always on the Pareto front (nothing beats it on time).
    assert data["profiles"][0]["pareto"] and data["profiles"][0]["frame_ms"] == min(p["frame_ms"] for p in profiles.values())
    # FLIP error maps beside the renders.
    heat = np.asarray(Image.open(tmp_path / "img" / "LOW" / "default.flip.png"))
    assert heat.shape == (24, 40, 3) and heat.max() > 60


@pytest.mark.gl
def test_a_still_pack_is_not_accumulated(disc, runner, tmp_path):
    _out, data = _bench(runner, disc, tmp_path, "--reference", "converged", "-D", "GRAIN=false", "--supersample", "1")
    made = data["reference_made"]
    assert "accumulated" not in made and "supersampled" not in made and "RING_SAMPLES=8" in made


@pytest.mark.gl
def test_sweep_measures_one_option_and_draws_its_curve(disc, runner, tmp_path):
    out, data = _bench(runner, disc, tmp_path, "--profile", "LOW", "--sweep", "RING_SAMPLES=1,2,8")
    assert data["kind"] == "sweep"
    labels = [p["profile"] for p in data["profiles"]]
    assert sorted(labels) == ["RING_SAMPLES=1", "RING_SAMPLES=2", "RING_SAMPLES=8"]
    assert {p["profile"]: p["defines"]["RING_SAMPLES"] for p in data["profiles"]}["RING_SAMPLES=2"] == "2"
    # The pass the option drives, named for the curve (which one, timing noise may decide here).
    assert data["sweep_pass"] in data["cases"][0]["passes"]
    curve = np.asarray(Image.open(tmp_path / "b.sweep.png").convert("RGB"))
    assert curve.shape == (440, 720, 3)
    blue = (curve[..., 2] > 150) & (curve[..., 0] < 80)
    red = (curve[..., 0] > 150) & (curve[..., 1] < 90) & (curve[..., 2] < 90)
    assert blue.mean() > 0.0005 and red.mean() > 0.0005  # the ms curve and the error curve


@pytest.mark.gl
def test_ablation_reports_cost_and_contribution(disc, runner, tmp_path):
    out, data = _bench(runner, disc, tmp_path, "--profile", "HIGH", "--ablate", "GRAIN")
    assert data["kind"] == "ablation" and data["reference"] == "HIGH"
    profiles = {p["profile"]: p for p in data["profiles"]}
    assert set(profiles) == {"HIGH", "-GRAIN"}
    assert profiles["HIGH"]["flip"] == 0.0 and profiles["-GRAIN"]["flip"] > 0.0  # the grain contributes
    assert "Ablation on HIGH" in out and "GRAIN" in out


def test_sweep_and_ablate_are_usage_errors_together_or_with_profiles(disc, runner, tmp_path):
    r = runner.invoke(main, ["bench", str(disc), "--sweep", "RING_SAMPLES=1,2", "--ablate", "GRAIN"])
    assert r.exit_code == 2 and "cannot be combined" in r.output
    r = runner.invoke(main, ["bench", str(disc), "--sweep", "RING_SAMPLES=1,2", "--profile", "LOW", "--profile", "HIGH"])
    assert r.exit_code == 2 and "at most one --profile" in r.output
    r = runner.invoke(main, ["bench", str(disc), "--sweep", "RING_SAMPLES"])
    assert r.exit_code == 2 and "OPTION=V1,V2" in r.output
