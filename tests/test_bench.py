"""`enigma-pack bench`: the error metric, the speed/accuracy table, the plot and the images, and its
diagnostics for bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image

from enigma_pack.app.bench import ImageError, image_error
from enigma_pack.app.bench_plot import _ticks
from enigma_pack.cli import main

# -- the metric ----------------------------------------------------------------------------------


def test_identical_images_have_no_error():
    a = np.random.default_rng(1).integers(0, 256, (9, 16, 4), dtype=np.uint8)
    e = image_error(a, a.copy())
    assert e == ImageError(0.0, 0.0, math.inf)
    assert e.to_json()["psnr"] is None  # JSON has no infinity


def test_error_is_the_per_pixel_worst_channel():
    a = np.zeros((10, 10, 4), np.uint8)
    b = a.copy()
    b[0, 0] = (30, 5, 0, 255)  # alpha is ignored; the worst channel (30) counts
    b[5, 5, 2] = 10
    e = image_error(b, a)
    assert e.mean == pytest.approx((30 + 10) / 100)
    assert e.share == pytest.approx(1 / 100)  # only the first pixel is off by more than 24
    mse = (30 ** 2 + 5 ** 2 + 10 ** 2) / 300
    assert e.psnr == pytest.approx(10 * math.log10(255 ** 2 / mse))


def test_extremes_of_the_metric():
    black, white = np.zeros((4, 4, 3), np.uint8), np.full((4, 4, 3), 255, np.uint8)
    e = image_error(black, white)
    assert (e.mean, e.share, e.psnr) == (255.0, 1.0, 0.0)
    one = black.copy()
    one[0, 0, 0] = 1
    assert image_error(one, black).psnr == pytest.approx(10 * math.log10(255 ** 2 * 48), rel=1e-12)
    with pytest.raises(ValueError):
        image_error(black, np.zeros((4, 5, 3), np.uint8))


@pytest.mark.parametrize("span", [0.7, 1.0, 9.5, 14.6, 160.0, 2300.0])
def test_plot_ticks_are_round_and_cover_the_axis(span):
    ticks = _ticks(span)
    assert ticks[0] == 0 and 3 <= len(ticks) <= 11
    step = ticks[1] - ticks[0]
    mantissa = step / 10 ** math.floor(math.log10(step))
    assert round(mantissa, 6) in (1.0, 2.0, 5.0)
    assert ticks[-1] <= span < ticks[-1] + step


# -- the command on a two-profile pack -----------------------------------------------------------

VSH = """#version 330 core
in vec3 vaPosition;
in vec2 vaUV0;
out vec2 texcoord;
void main() {
    gl_Position = vec4(vaPosition * 2.0 - 1.0, 1.0);
    texcoord = vaUV0;
}
"""

# FAST paints 128/255 grey; SLOW loops (more work per pixel) and paints 191/255.
FSH = """#version 330 core
#define QUALITY 0 // [0 1]
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    float v = 128.0 / 255.0;
#if QUALITY == 1
    float acc = 0.0;
    for (int i = 0; i < 64; i++) {
        acc += sin(float(i) + texcoord.x);
    }
    v = 191.0 / 255.0 + acc * 1e-9;
#endif
    out0 = vec4(v, v, v, 1.0);
}
"""

PROPS = "profile.FAST = QUALITY=0\nprofile.SLOW = QUALITY=1\n"


@pytest.fixture
def two_profiles(make_pack):
    return make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": FSH, "shaders/shaders.properties": PROPS})


@pytest.mark.gl
def test_bench_measures_every_profile_and_compares_with_the_reference(two_profiles, runner, tmp_path):
    plot, js, images = tmp_path / "b.png", tmp_path / "b.json", tmp_path / "img"
    r = runner.invoke(main, ["bench", str(two_profiles), "--size", "32x18", "--frames", "2", "--warmup", "0",
                             "--reference", "SLOW", "--plot", str(plot), "--json", str(js), "--images", str(images)])
    assert r.exit_code == 0, r.output
    assert "GPU ms per pass" in r.output and "Speed against accuracy" in r.output
    assert "FAST" in r.output and "SLOW" in r.output and "composite" in r.output
    data = json.loads(js.read_text())
    assert data["reference"] == "SLOW" and data["size"] == [32, 18] and data["frames"] == 2
    cases = {c["profile"]: c for c in data["cases"]}
    assert set(cases) == {"FAST", "SLOW"}
    for c in cases.values():
        assert c["scene"] == "default"
        assert "composite" in c["passes"] and all(v >= 0 for v in c["passes"].values())
        assert c["frame_ms"] == pytest.approx(sum(c["passes"].values()))
    assert cases["SLOW"]["error"] == {"mean": 0.0, "share": 0.0, "psnr": None, "flip": 0.0}
    # 191 - 128 on every channel of every pixel.
    assert cases["FAST"]["error"]["mean"] == pytest.approx(63.0, abs=1.0)
    assert cases["FAST"]["error"]["share"] == 1.0
    assert 0.05 < cases["FAST"]["error"]["flip"] < 1.0  # grey 128 against 191: clearly visible
    assert [p["profile"] for p in data["profiles"]] == sorted(("FAST", "SLOW"), key=lambda p: cases[p]["frame_ms"])
    # The renders themselves, and the pictures.
    fast = np.asarray(Image.open(images / "FAST" / "default.png"))
    assert abs(int(fast[..., 0].mean()) - 128) <= 1
    from enigma_runtime.debug import contact_sheet_size

    sheet = Image.open(images / "sheet.png")
    assert sheet.size == contact_sheet_size(2, 1, (32, 18))  # the runtime's sheet: profiles × scenes
    chart = np.asarray(Image.open(plot).convert("RGB"))
    assert chart.shape == (440, 720, 3)
    assert (chart.sum(axis=2) < 200).mean() > 0.002  # axes and labels were drawn
    red = (chart[..., 0] > 150) & (chart[..., 1] < 90) & (chart[..., 2] < 90)
    assert red.mean() > 0.0005  # the Pareto front (both profiles are on it here)


@pytest.mark.gl
def test_bench_defaults_to_every_profile_and_the_richest_reference(two_profiles, runner, tmp_path):
    """The default reference is the profile asking for the most (QUALITY=1 here), whatever three
    noisy frames say about their times; run it a few times to be sure timing cannot flip it."""
    for i in range(3):
        js = tmp_path / f"b{i}.json"
        r = runner.invoke(main, ["bench", str(two_profiles), "--size", "16x9", "--frames", "1", "--warmup", "0",
                                 "--plot", str(tmp_path / "p.png"), "--json", str(js)])
        assert r.exit_code == 0, r.output
        data = json.loads(js.read_text())
        assert {p["profile"] for p in data["profiles"]} == {"FAST", "SLOW"}
        assert data["reference"] == "SLOW" and "richest" in data["reference_made"]


@pytest.mark.gl
def test_the_richest_profile_counts_effects_first(make_pack, runner, tmp_path):
    # LOW turns the effect off but raises a value; HIGH keeps the effect on: HIGH is the reference.
    fsh = FSH.replace("#define QUALITY 0 // [0 1]", "#define QUALITY 0 // [0 1]\n#define GLOW // an effect").replace(
        "    out0 = vec4(v, v, v, 1.0);", "#ifdef GLOW\n    v *= 1.0;\n#endif\n    out0 = vec4(v, v, v, 1.0);")
    pack = make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": fsh,
                      "shaders/shaders.properties": "profile.LOW = !GLOW QUALITY=1\nprofile.HIGH = GLOW QUALITY=0\n"})
    js = tmp_path / "b.json"
    r = runner.invoke(main, ["bench", str(pack), "--size", "16x9", "--frames", "1", "--warmup", "0",
                             "--plot", str(tmp_path / "p.png"), "--json", str(js)])
    assert r.exit_code == 0, r.output
    assert json.loads(js.read_text())["reference"] == "HIGH"


def test_bench_reference_must_be_measured(two_profiles, runner, tmp_path):
    r = runner.invoke(main, ["bench", str(two_profiles), "--profile", "FAST", "--reference", "SLOW",
                             "--plot", str(tmp_path / "p.png"), "--format", "concise"])
    assert r.exit_code == 1
    assert "EP521" in r.output and "Traceback" not in r.output


def test_bench_rejects_two_scenes_of_one_name(two_profiles, runner, tmp_path):
    r = runner.invoke(main, ["bench", str(two_profiles), "--scene", "default", "--scene", "default",
                             "--plot", str(tmp_path / "p.png"), "--format", "concise"])
    assert r.exit_code == 1
    assert "EP520" in r.output and "Traceback" not in r.output


def test_bench_failure_is_not_buried_under_warnings(make_pack, runner, tmp_path):
    """As `build` and `render`: errors, then a count of the warnings (`--warnings` prints them)."""
    pack = make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": FSH,
                      "shaders/shaders.properties": PROPS + "\nnot.a.key = 1\nnor.this = 2\n"})
    args = ["bench", str(pack), "--profile", "NOPE", "--plot", str(tmp_path / "p.png"), "--format", "concise"]
    r = runner.invoke(main, args)
    assert r.exit_code == 2, r.output
    assert "EP231" in r.output and "EP240" not in r.output
    assert "warnings not shown" in r.output and "bench failed" in r.output
    assert r.output.index("EP231") < r.output.index("warnings not shown") < r.output.index("bench failed")
    shown = runner.invoke(main, [*args, "--warnings"])
    assert shown.exit_code == 2 and "EP240" in shown.output and "EP231" in shown.output


@pytest.mark.gl
def test_bench_reports_pack_errors_with_their_code(make_pack, runner, tmp_path):
    pack = make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": FSH.replace("out0 = ", "out0 = undefinedThing + "),
                      "shaders/shaders.properties": PROPS})
    r = runner.invoke(main, ["bench", str(pack), "--size", "16x9", "--frames", "1", "--warmup", "0",
                             "--plot", str(tmp_path / "p.png"), "--format", "concise"])
    assert r.exit_code == 1, r.output
    assert "EP431" in r.output and "composite.fsh:" in r.output and "Traceback" not in r.output
    assert not (tmp_path / "p.png").exists()


@pytest.mark.gl
def test_a_profile_that_does_not_compile_is_reported_and_the_others_measured(make_pack, runner, tmp_path):
    broken = FSH.replace("v = 191.0 / 255.0 + acc * 1e-9;", "v = 191.0 / 255.0 + acc * undefinedThing;")
    pack = make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": broken, "shaders/shaders.properties": PROPS})
    js = tmp_path / "b.json"
    r = runner.invoke(main, ["bench", str(pack), "--size", "16x9", "--frames", "1", "--warmup", "0",
                             "--plot", str(tmp_path / "p.png"), "--json", str(js), "--format", "concise"])
    assert r.exit_code == 1, r.output
    assert "EP431" in r.output and "Profile `SLOW`" in r.output and "Traceback" not in r.output
    assert "bench incomplete" in r.output
    data = json.loads(js.read_text())
    assert data["failed"] == ["SLOW"] and data["reference"] == "FAST"
    assert [c["profile"] for c in data["cases"]] == ["FAST"]
    assert (tmp_path / "p.png").is_file()
