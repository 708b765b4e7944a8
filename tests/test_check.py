"""`enigma-pack check`: configuration, golden bootstrap and comparison, statuses, report folder, CI output."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from enigma_pack.app.check import CheckOptions, Tolerance, compare, heat_map, run_check
from enigma_pack.cli import main

REPO = Path(__file__).resolve().parent.parent
SIZE = (64, 36)

# composite fills colortex0 with grey and a 20 x 10 box (GL rows 5..14, so image rows 21..30 from the
# top, columns 10..29) of brightness BOX; the engine pack supplies every other program.
_VSH = """#version 330 core
in vec3 vaPosition;
void main() { gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0); }
"""
_FSH = """#version 330 core
#define BRIGHT // a brighter box
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    vec2 p = gl_FragCoord.xy;
#ifdef BRIGHT
    const float BOX = %s;
#else
    const float BOX = 0.5;
#endif
    bool box = p.x >= 10.0 && p.x < 30.0 && p.y >= 5.0 && p.y < 15.0;
    out0 = vec4(box ? vec3(BOX) : vec3(0.25, 0.3, 0.35), 1.0);
}
"""
BOX_ROWS, BOX_COLS = slice(21, 31), slice(10, 30)
_SCENE = """name: tiny
world: {seed: 3, size_chunks: 2}
camera: {position: [16, 80, 4], yaw: 0, pitch: 20}
time_ticks: 6000
"""
_CONFIG = "scenes: [scenes/tiny.yaml]\nsize: [64, 36]\n"

# composite writes a clean RGBA16F colortex3; composite1 writes 0/0 into a 10 x 3 box of it.
_NAN_COMPOSITE = """#version 330 core
/*
const int colortex3Format = RGBA16F;
*/
/* RENDERTARGETS: 3 */
layout(location = 0) out vec4 out3;
void main() { out3 = vec4(0.25); }
"""
_NAN_COMPOSITE1 = """#version 330 core
/* RENDERTARGETS: 3 */
layout(location = 0) out vec4 out3;
uniform float frameTimeCounter;
void main() {
    vec2 p = gl_FragCoord.xy;
    bool hit = p.x >= 20.0 && p.x < 30.0 && p.y >= 10.0 && p.y < 13.0;
    float zero = frameTimeCounter * 0.0;
    out3 = hit ? vec4(zero / zero) : vec4(0.5);
}
"""


def tiny_files(box: str = "0.8", config: str = _CONFIG, **extra: str) -> dict[str, str]:
    files = {
        "shaders/composite.vsh": _VSH,
        "shaders/composite.fsh": _FSH % box,
        "scenes/tiny.yaml": _SCENE,
        "enigma-check.yaml": config,
    }
    files.update(extra)
    return files


@pytest.fixture
def check(runner, tmp_path):
    """``check(pack, *args) -> Result``: the CLI with the report in tmp (``--report`` unless given)."""

    def invoke(pack: Path, *args: str, env: dict | None = None):
        argv = ["check", str(pack), *args]
        if "--report" not in args:
            argv += ["--report", str(tmp_path / "report")]
        if "--format" not in args:
            argv += ["--format", "concise"]
        return runner.invoke(main, argv, env=env)

    return invoke


def results(report: Path) -> dict:
    return json.loads((report / "results.json").read_text())


def png(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"))


# -- the metric (no GL) --------------------------------------------------------------------------

COMPARE_CASES = [
    # (id, golden value, render value, changed pixels of 100, within tolerance)
    ("identical", 100, 100, 100, True),
    ("faint-everywhere", 100, 101, 100, True),  # mean 1 <= 1.5
    ("mean-too-high", 100, 102, 100, False),  # mean 2 > 1.5
    ("one-pixel-huge", 0, 255, 1, False),  # share 1 % is allowed, the mean 2.55 is not
    ("one-pixel-large", 0, 100, 1, True),  # mean 1.0, share 1 %
    ("two-pixels-large", 0, 60, 2, False),  # mean 1.2, share 2 % > 1 %
]


@pytest.mark.parametrize("name, a, b, changed, ok", COMPARE_CASES, ids=[c[0] for c in COMPARE_CASES])
def test_compare_uses_mean_and_share_of_the_max_channel_difference(name, a, b, changed, ok):
    golden = np.full((10, 10, 3), a, np.uint8)
    image = golden.copy()
    image.reshape(-1, 3)[:changed, 1] = b  # one channel only: the metric takes the max over channels
    c = compare(golden, image, Tolerance())
    assert c.max == abs(b - a)
    assert c.mean == pytest.approx(abs(b - a) * changed / 100)
    assert c.share == pytest.approx(changed / 100 if abs(b - a) > 24 else 0.0)
    assert c.ok is ok


def test_heat_map_is_black_exactly_where_nothing_differs():
    diff = np.array([[0, 1, 2, 31, 32, 255]], np.int16)
    heat = heat_map(diff)
    assert heat.shape == (1, 6, 3) and heat.dtype == np.uint8
    assert (heat.any(axis=2) == (diff > 0)).all()
    assert heat[0, 5].tolist() == [255, 255, 255]
    assert heat[0, 1, 0] < heat[0, 2, 0] < heat[0, 3, 0]  # brighter as the difference grows


def test_check_module_imports_without_moderngl():
    code = "import sys, enigma_pack.app.check, enigma_pack.cli.check; print('moderngl' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "False"


# -- configuration (no GL: a bad configuration stops before lint and render) ---------------------

BAD_CONFIGS = [
    # (id, enigma-check.yaml, code, line, text in the message)
    ("unknown-key", "scene: [default]\nsize: [64, 36]\n", "EP501", 1, "did you mean `scenes`"),
    ("scene-outside-pack", "size: [64, 36]\nscenes:\n  - default\n  - ../outside.yaml\n", "EP503", 4,
     "climbs above the pack root"),
    ("absolute-scene", "scenes: [/etc/scene.yaml]\n", "EP503", 1, "is absolute"),
    ("size-wrong-type", "scenes: [default]\nsize: 64\n", "EP502", 2, "`size` must be"),
    ("scenes-not-a-list", "scenes: default\n", "EP502", 1, "`scenes` must be a list"),
    ("tolerance-unknown-key", "tolerance:\n  mean: 1.0\n  pixels: 10\n", "EP501", 3, "did you mean `pixel`"),
    ("tolerance-out-of-range", "tolerance: {share: 2}\n", "EP502", 1, "`tolerance.share`"),
    ("yaml-syntax", "scenes: [default\nsize: [1, 2]\n", "EP500", 2, "Invalid YAML"),
    ("not-a-mapping", "- default\n", "EP500", 1, "must be a mapping"),
    ("duplicate-key", "size: [64, 36]\nsize: [32, 18]\n", "EP500", 2, "appears twice"),
    ("empty-scenes", "scenes: []\n", "EP506", None, "nothing to check"),
]


@pytest.mark.parametrize("name, config, code, line, text", BAD_CONFIGS, ids=[c[0] for c in BAD_CONFIGS])
def test_bad_config_is_a_coded_diagnostic_at_its_line(check, make_pack, tmp_path, name, config, code, line, text):
    pack = make_pack(tiny_files(config=config))
    r = check(pack, "--no-lint")
    assert r.exit_code == 1, r.output
    assert "Traceback" not in r.output
    diag = next((ln for ln in r.stderr.splitlines() if f" {code} " in ln), None)
    assert diag is not None, r.output
    if line is not None:
        assert f"enigma-check.yaml:{line}:" in diag, diag
    assert text in diag, diag
    # The report still says why: complete, with no case run.
    data = results(tmp_path / "report")
    assert data["ok"] is False and data["cases"] == []
    assert code in [d["code"] for d in data["diagnostics"]]


@pytest.mark.gl
def test_unknown_scene_name_gets_did_you_mean(check, make_pack, gl):
    pack = make_pack(tiny_files(config="scenes: [showcase_noon_watr]\nsize: [64, 36]\n"))
    r = check(pack, "--no-lint")
    assert r.exit_code == 1, r.output
    line = next(ln for ln in r.stderr.splitlines() if " EP504 " in ln)
    assert "enigma-check.yaml:1:" in line and "showcase_noon_water" in line
    assert "ERROR" in r.stdout


# -- golden bootstrap, pass, fail, missing ---------------------------------------------------------


@pytest.mark.gl
def test_bootstrap_then_pass_then_fail_with_a_diff_where_the_image_changed(check, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files())
    report = tmp_path / "report"
    r = check(pack, "--update-goldens", "--no-lint")
    assert r.exit_code == 0, r.output
    golden = pack / "goldens" / "default" / "tiny.png"
    assert golden.is_file()
    meta = json.loads(golden.with_suffix(".json").read_text())
    assert meta["renderer"] == gl.info["GL_RENDERER"]
    assert meta["size"] == list(SIZE) and meta["profile"] == "default"
    assert meta["tolerance"] == {"mean": 1.5, "pixel": 24, "share": 0.01} and "metric" in meta
    assert results(report)["cases"][0]["status"] == "WRITTEN"
    assert "check passed: 1 case" in r.stderr

    r = check(pack, "--no-lint")
    assert r.exit_code == 0, r.output
    case = results(report)["cases"][0]
    assert (case["status"], case["mean"], case["max"]) == ("PASS", 0.0, 0)

    # A changed shader constant in a copy of the pack; the copy's goldens are the original's.
    changed = tmp_path / "changed"
    shutil.copytree(pack, changed)
    (changed / "shaders" / "composite.fsh").write_text(_FSH % "0.2")
    r = check(changed, "--no-lint")
    assert r.exit_code == 1, r.output
    case = results(report)["cases"][0]
    assert case["status"] == "FAIL" and case["code"] == "EP510"
    assert case["share"] == pytest.approx(200 / (64 * 36), abs=1e-6) and case["mean"] > 1.5
    assert "check failed: 1 of 1 case failed (1 FAIL)" in r.stderr
    render, gold, diff = (png(report / case["paths"][k]) for k in ("render", "golden", "diff"))
    assert np.array_equal(gold, png(golden))
    moved = (render != gold).any(axis=2)
    assert np.array_equal(diff.any(axis=2), moved)
    expected = np.zeros(moved.shape, bool)
    expected[BOX_ROWS, BOX_COLS] = True
    assert np.array_equal(moved, expected)


@pytest.mark.gl
def test_missing_golden_fails_and_update_writes_it(check, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files())
    assert check(pack, "--update-goldens", "--no-lint").exit_code == 0
    (pack / "goldens" / "default" / "tiny.png").unlink()
    r = check(pack, "--no-lint")
    assert r.exit_code == 1, r.output
    case = results(tmp_path / "report")["cases"][0]
    assert case["status"] == "MISSING" and case["code"] == "EP509"
    assert (tmp_path / "report" / case["paths"]["render"]).is_file()  # the render is there to review
    assert "MISSING" in r.stdout


@pytest.mark.gl
def test_size_mismatch_is_a_fail_that_names_both_sizes(check, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files())
    assert check(pack, "--update-goldens", "--no-lint").exit_code == 0
    r = check(pack, "--no-lint", "--size", "32x18")
    assert r.exit_code == 1, r.output
    case = results(tmp_path / "report")["cases"][0]
    assert case["status"] == "FAIL" and case["code"] == "EP511"
    assert "64x36" in case["message"] and "32x18" in case["message"]


@pytest.mark.gl
def test_profiles_of_the_config_get_their_own_goldens(check, make_pack, tmp_path, gl):
    config = "scenes: [scenes/tiny.yaml]\nprofiles: [LOW, HIGH]\nsize: [64, 36]\ngoldens: ../common-goldens\n"
    props = "profile.LOW = !BRIGHT\nprofile.HIGH = BRIGHT\n"
    pack = make_pack(tiny_files(config=config, **{"shaders/shaders.properties": props}))
    r = check(pack, "--update-goldens", "--no-lint")
    assert r.exit_code == 0, r.output
    goldens = tmp_path / "common-goldens"
    low, high = png(goldens / "LOW" / "tiny.png"), png(goldens / "HIGH" / "tiny.png")
    assert low[25, 15].tolist() != high[25, 15].tolist()  # inside the box: 0.5 vs 0.8
    assert low[0, 0].tolist() == high[0, 0].tolist()
    # --profile overrides the list.
    r = check(pack, "--no-lint", "--profile", "HIGH")
    assert r.exit_code == 0, r.output
    assert [(c["profile"], c["status"]) for c in results(tmp_path / "report")["cases"]] == [("HIGH", "PASS")]


@pytest.mark.gl
def test_check_render_equals_enigma_pack_render(check, runner, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files())
    assert check(pack, "--update-goldens", "--no-lint").exit_code == 0
    out = tmp_path / "r.png"
    r = runner.invoke(main, ["render", str(pack), "--scene", str(pack / "scenes" / "tiny.yaml"), "--size", "64x36",
                             "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert np.array_equal(png(out), png(pack / "goldens" / "default" / "tiny.png"))


# -- errors, non-finite values, other renderers ---------------------------------------------------


@pytest.mark.gl
def test_glsl_error_fails_with_its_code_and_line(check, make_pack, tmp_path, gl):
    broken = (REPO / "tests" / "runtime_packs" / "broken_glsl" / "shaders" / "composite.fsh").read_text()
    pack = make_pack(tiny_files(**{"shaders/composite.fsh": broken}))
    r = check(pack)  # with lint, through the driver
    assert r.exit_code == 1, r.output
    assert "Traceback" not in r.output
    lines = [ln for ln in r.stderr.splitlines() if " EP401 " in ln]
    assert any("shaders/composite.fsh:6:" in ln and "undeclaredValue" in ln for ln in lines), r.stderr
    # The runtime's own compile error at the same line is not printed a second time.
    assert not [ln for ln in r.stderr.splitlines() if " EP431 " in ln and "composite.fsh:6:" in ln]
    data = results(tmp_path / "report")
    assert data["lint"]["ran"] and data["lint"]["errors"] >= 1
    assert [(c["status"], c["code"]) for c in data["cases"]] == [("ERROR", "EP508")]


@pytest.mark.gl
def test_nan_in_a_float_target_is_nonfinite_naming_pass_and_target(check, make_pack, tmp_path, gl):
    files = {"shaders/composite.vsh": _VSH, "shaders/composite1.vsh": _VSH,
             "shaders/composite.fsh": _NAN_COMPOSITE, "shaders/composite1.fsh": _NAN_COMPOSITE1,
             "scenes/tiny.yaml": _SCENE, "enigma-check.yaml": _CONFIG}
    pack = make_pack(files)
    r = check(pack, "--no-lint", "--update-goldens")
    assert r.exit_code == 1, r.output  # a NaN render is never recorded as a golden
    assert not (pack / "goldens" / "default" / "tiny.png").exists()
    case = results(tmp_path / "report")["cases"][0]
    assert case["status"] == "NONFINITE" and case["code"] == "EP444"
    assert "`composite1`" in case["message"] and "`colortex3`" in case["message"]
    assert "30 of 2304 pixels" in case["message"]
    line = next(ln for ln in r.stderr.splitlines() if " EP444 " in ln)
    assert "shaders/composite1.fsh:1:1" in line


@pytest.mark.gl
def test_nonfinite_warn_judges_the_case_by_its_image_and_keeps_ep444_as_a_warning(check, make_pack, tmp_path, gl):
    """A pack that writes NaN on purpose (Photon stores a 1e6 sentinel in an RGB16F target and tests
    `isnan` on its reads; its image is fine) can say so: `nonfinite: warn` records and passes the
    case, EP444 still reported, as a warning; `--nonfinite fail` overrides the file."""
    config = _CONFIG + "nonfinite: warn\n"
    files = {"shaders/composite.vsh": _VSH, "shaders/composite1.vsh": _VSH,
             "shaders/composite.fsh": _NAN_COMPOSITE, "shaders/composite1.fsh": _NAN_COMPOSITE1,
             "scenes/tiny.yaml": _SCENE, "enigma-check.yaml": config}
    pack = make_pack(files)
    r = check(pack, "--no-lint", "--update-goldens")
    assert r.exit_code == 0, r.output
    assert (pack / "goldens" / "default" / "tiny.png").is_file()
    data = results(tmp_path / "report")
    assert [c["status"] for c in data["cases"]] == ["WRITTEN"]
    warned = [d for d in data["diagnostics"] if d["code"] == "EP444"]
    assert warned and warned[0]["severity"] == "warning", data["diagnostics"]
    assert check(pack, "--no-lint").exit_code == 0  # against the golden just written: PASS
    r = check(pack, "--no-lint", "--nonfinite", "fail")
    assert r.exit_code == 1
    assert results(tmp_path / "report")["cases"][0]["status"] == "NONFINITE"
    (pack / "enigma-check.yaml").write_text(_CONFIG + "nonfinite: sometimes\n")
    r = check(pack, "--no-lint")
    assert r.exit_code == 1 and "`nonfinite` must be `fail`" in r.stderr, r.stderr


@pytest.mark.gl
def test_golden_from_another_renderer_only_warns(check, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files())
    assert check(pack, "--update-goldens", "--no-lint").exit_code == 0
    meta = pack / "goldens" / "default" / "tiny.json"
    info = json.loads(meta.read_text())
    info["renderer"] = "NVIDIA H100 80GB HBM3/PCIe/SSE2"
    meta.write_text(json.dumps(info))
    (pack / "shaders" / "composite.fsh").write_text(_FSH % "0.2")  # beyond tolerance, yet only a warning
    r = check(pack, "--no-lint", "--format", "github")
    assert r.exit_code == 0, r.output
    case = results(tmp_path / "report")["cases"][0]
    assert case["status"] == "RENDERER-DIFFERS" and case["code"] == "EP512"
    assert case["golden_renderer"] == "NVIDIA H100 80GB HBM3/PCIe/SSE2" and case["share"] > 0.01
    assert "beyond tolerance" in case["message"]
    assert any(ln.startswith("::warning file=") and ",line=1,title=enigma-pack check::default/tiny: RENDERER-DIFFERS" in ln
               for ln in r.stderr.splitlines()), r.stderr
    assert "check passed: 1 case, 1 warning" in r.stderr
    page = (tmp_path / "report" / "index.html").read_text()
    assert "pixels differ across drivers" in page


# -- CI output ------------------------------------------------------------------------------------


@pytest.mark.gl
def test_github_format_annotates_failures_and_writes_the_step_summary(check, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files())
    summary = tmp_path / "summary.md"
    summary.write_text("earlier step\n")
    r = check(pack, "--no-lint", "--format", "github", env={"GITHUB_STEP_SUMMARY": str(summary)})
    assert r.exit_code == 1, r.output
    errors = [ln for ln in r.stderr.splitlines() if ln.startswith("::error file=") and "title=enigma-pack check::" in ln]
    # The annotation names the golden file (from the working folder), so GitHub attaches it there.
    assert errors and "title=enigma-pack check::default/tiny: MISSING" in errors[0]
    where = errors[0].split("::")[1].split(" ", 1)[1]
    file = dict(kv.split("=", 1) for kv in where.split(","))["file"]
    assert (Path.cwd() / file).resolve() == (pack / "goldens" / "default" / "tiny.png").resolve()
    text = summary.read_text()
    assert text.startswith("earlier step\n")  # appended, not replaced
    assert "| profile | scene | status |" in text and "| default | tiny | ❌ MISSING |" in text


@pytest.mark.gl
def test_results_json_has_the_documented_fields(check, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files())
    assert check(pack, "--update-goldens", "--no-lint").exit_code == 0
    r = check(pack, "--format", "json")  # with lint
    assert r.exit_code == 0, r.output
    printed = json.loads(r.stdout)
    data = results(tmp_path / "report")
    assert printed == data
    assert data["schema_version"] == 1
    assert data["pack"] == str(pack) and data["renderer"] == gl.info["GL_RENDERER"]
    assert data["ok"] is True and data["size"] == [64, 36]
    assert data["tolerance"] == {"mean": 1.5, "pixel": 24, "share": 0.01}
    assert data["totals"]["cases"] == 1 and data["totals"]["failed"] == 0 and data["totals"]["by_status"]["PASS"] == 1
    assert data["lint"]["ran"] is True and {"errors", "warnings", "profiles"} <= set(data["lint"])
    (case,) = data["cases"]
    assert {"profile", "scene", "status", "mean", "share", "max", "paths", "message"} <= set(case)
    assert (case["profile"], case["scene"], case["status"]) == ("default", "tiny", "PASS")
    for key in ("render", "golden", "diff", "flip"):
        assert (tmp_path / "report" / case["paths"][key]).is_file()
    assert case["flip"] == 0.0  # the golden was just recorded from the same render
    assert case["paths"]["golden_file"] == str(pack / "goldens" / "default" / "tiny.png")


@pytest.mark.gl
def test_index_html_is_self_contained(check, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files())
    check(pack, "--update-goldens", "--no-lint")
    (pack / "shaders" / "composite.fsh").write_text(_FSH % "0.2")
    check(pack, "--no-lint")
    page = (tmp_path / "report" / "index.html").read_text()
    assert "check failed: 1 of 1 case failed" in page
    assert 'class="st st-FAIL"' in page
    # golden | render | diff | FLIP: the report folder's own files, referenced (each stored once).
    import re

    sources = re.findall(r'<img class="thumb" src="([^"]+)"', page)
    assert len(sources) == 4 and "data:" not in page
    assert all((tmp_path / "report" / src).is_file() for src in sources)
    assert "http://" not in page and "https://" not in page and "<script" not in page


# -- the report folder is replaced only by a complete one -----------------------------------------


def _leftovers(report: Path) -> list[str]:
    return sorted(p.name for p in report.parent.iterdir() if p.name.startswith(f".{report.name}."))


@pytest.mark.gl
def test_a_failing_build_replaces_the_report_with_a_complete_one(check, make_pack, tmp_path, gl):
    good = make_pack(tiny_files(), name="good")
    report = tmp_path / "report"
    assert check(good, "--update-goldens", "--no-lint").exit_code == 0
    assert (report / "default" / "tiny.render.png").is_file()
    bad = make_pack(tiny_files(**{"shaders/composite.fsh": '#version 330 core\n#include "/lib/missing.glsl"\n'
                                                           "void main() {}\n"}), name="bad")
    r = check(bad, "--no-lint")
    assert r.exit_code == 1, r.output
    assert "Traceback" not in r.output
    data = results(report)
    assert data["pack"] == str(bad)
    assert [(c["status"], c["code"]) for c in data["cases"]] == [("ERROR", "EP507")]
    assert (report / "index.html").is_file()
    assert not (report / "default" / "tiny.render.png").exists()  # nothing of the old run mixed in
    assert _leftovers(report) == []


@pytest.mark.gl
def test_a_crash_mid_way_leaves_the_old_report_untouched(make_pack, tmp_path, gl, monkeypatch):
    import enigma_pack.app.check.run as check_module

    pack = make_pack(tiny_files())
    report = tmp_path / "report"
    first = run_check(pack, CheckOptions(update_goldens=True, lint=False, report=report))
    assert first.ok and first.report == report
    before = (report / "results.json").read_text()

    def crash(*_args, **_kwargs):
        raise RuntimeError("simulated crash")

    monkeypatch.setattr(check_module, "_judge", crash)
    with pytest.raises(RuntimeError, match="simulated crash"):
        run_check(pack, CheckOptions(lint=False, report=report))
    assert (report / "results.json").read_text() == before
    assert (report / "default" / "tiny.render.png").is_file()
    assert _leftovers(report) == []


def test_a_folder_that_is_not_a_report_is_never_replaced(check, make_pack, tmp_path):
    pack = make_pack(tiny_files())
    precious = tmp_path / "src"
    precious.mkdir()
    (precious / "keep.txt").write_text("mine")
    r = check(pack, "--no-lint", "--report", str(precious))
    assert r.exit_code == 1, r.output
    line = next(ln for ln in r.stderr.splitlines() if " EP515 " in ln)
    assert "not a check report" in line
    assert sorted(p.name for p in precious.iterdir()) == ["keep.txt"]
    assert _leftovers(precious) == []


@pytest.mark.gl
def test_golden_without_sidecar_is_compared_with_a_warning(check, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files())
    assert check(pack, "--update-goldens", "--no-lint").exit_code == 0
    assert sorted(p.name for p in (pack / "goldens" / "default").iterdir()) == ["tiny.json", "tiny.png"]
    (pack / "goldens" / "default" / "tiny.json").unlink()
    r = check(pack, "--no-lint")
    assert r.exit_code == 0, r.output
    assert results(tmp_path / "report")["cases"][0]["status"] == "PASS"
    assert any(" EP516 " in ln for ln in r.stderr.splitlines()), r.stderr


@pytest.mark.gl
def test_flip_tolerance_gates_a_change_the_pixel_metric_lets_through(check, make_pack, tmp_path, gl):
    # The box goes from 0.8 to 0.76: 10 of 255 on 200 of 2304 pixels — within mean 1.5 and the
    # 24-level share, but a visible change that a tight FLIP limit catches.
    pack = make_pack(tiny_files("0.8"))
    check(pack, "--update-goldens", "--no-lint")
    (pack / "shaders" / "composite.fsh").write_text(_FSH % "0.76")
    loose = check(pack, "--no-lint", "--format", "json")
    assert loose.exit_code == 0, loose.output
    (case,) = json.loads(loose.stdout)["cases"]
    assert case["status"] == "PASS" and 0.0 < case["flip"] < 0.05
    tight = check(pack, "--no-lint", "--flip", str(case["flip"] / 2))
    assert tight.exit_code == 1 and "FLIP" in tight.output
    # The same limit from enigma-check.yaml, range-checked.
    (pack / "enigma-check.yaml").write_text(_CONFIG + f"tolerance: {{flip: {case['flip'] / 2}}}\n")
    assert check(pack, "--no-lint").exit_code == 1
    (pack / "enigma-check.yaml").write_text(_CONFIG + "tolerance: {flip: 2}\n")
    bad = check(pack, "--no-lint")
    assert bad.exit_code == 1 and "tolerance.flip" in bad.output


@pytest.mark.gl
def test_a_scene_with_options_renders_with_them_in_check_render_and_bench(check, runner, make_pack, tmp_path, gl):
    """`options:` in a scene builds the pack with them for that scene: the box is 0.5 grey without
    BRIGHT (0.8 with it), while the other scene of the same profile keeps the profile's build."""
    dim = _SCENE.replace("name: tiny", "name: dim") + "options: {BRIGHT: false}\n"
    config = "scenes: [scenes/tiny.yaml, scenes/dim.yaml]\nsize: [64, 36]\n"
    pack = make_pack(tiny_files(config=config, **{"scenes/dim.yaml": dim}))
    assert check(pack, "--update-goldens", "--no-lint").exit_code == 0
    bright = png(pack / "goldens" / "default" / "tiny.png")[BOX_ROWS, BOX_COLS, 0]
    dark = png(pack / "goldens" / "default" / "dim.png")[BOX_ROWS, BOX_COLS, 0]
    assert abs(int(bright.mean()) - 204) <= 1 and abs(int(dark.mean()) - 128) <= 1
    # render: the same image; and -D still wins over the scene's options.
    out = tmp_path / "r.png"
    r = runner.invoke(main, ["render", str(pack), "--scene", str(pack / "scenes" / "dim.yaml"), "--size", "64x36",
                             "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert np.array_equal(png(out), png(pack / "goldens" / "default" / "dim.png"))
    r = runner.invoke(main, ["render", str(pack), "--scene", str(pack / "scenes" / "dim.yaml"), "--size", "64x36",
                             "-D", "BRIGHT=true", "-o", str(out)])
    assert r.exit_code == 0 and abs(int(png(out)[BOX_ROWS, BOX_COLS, 0].mean()) - 204) <= 1
    # bench: each scene on its own build.
    r = runner.invoke(main, ["bench", str(pack), "--scene", str(pack / "scenes" / "tiny.yaml"), "--scene",
                             str(pack / "scenes" / "dim.yaml"), "--size", "64x36", "--frames", "1", "--warmup", "0",
                             "--plot", str(tmp_path / "b.png"), "--images", str(tmp_path / "img")])
    assert r.exit_code == 0, r.output
    assert abs(int(png(tmp_path / "img" / "default" / "dim.png")[BOX_ROWS, BOX_COLS, 0].mean()) - 128) <= 1
    assert abs(int(png(tmp_path / "img" / "default" / "tiny.png")[BOX_ROWS, BOX_COLS, 0].mean()) - 204) <= 1


def test_shards_are_disjoint_and_cover_the_grid():
    from enigma_pack.app.check.config import SceneRef
    from enigma_pack.app.check.run import shard_cases

    profiles = ("LOW", "HIGH", None)
    refs = tuple(SceneRef(f"s{i}", f"s{i}") for i in range(5))
    every = shard_cases(profiles, refs, None)
    for n in (1, 2, 3, 4, 7, 20):
        parts = [shard_cases(profiles, refs, (k, n)) for k in range(1, n + 1)]
        flat = [c for part in parts for c in part]
        assert sorted(flat, key=every.index) == every and len(flat) == len(set(flat))
        assert max(map(len, parts)) - min(map(len, parts)) <= 1  # balanced
    assert shard_cases(profiles, refs, (2, 3)) == shard_cases(profiles, refs, (2, 3))  # deterministic


@pytest.mark.gl
def test_sharded_checks_merge_into_the_report_of_one_run(check, make_pack, tmp_path, gl):
    dim = _SCENE.replace("name: tiny", "name: dim").replace("time_ticks: 6000", "time_ticks: 13000")
    config = "scenes: [scenes/tiny.yaml, scenes/dim.yaml]\nsize: [64, 36]\n"
    pack = make_pack(tiny_files(config=config, **{"scenes/dim.yaml": dim}))
    assert check(pack, "--update-goldens", "--no-lint").exit_code == 0
    whole = check(pack, "--no-lint", "--format", "json", "--report", str(tmp_path / "whole"))
    shards = []
    for k in (1, 2):
        r = check(pack, "--no-lint", "--shard", f"{k}/2", "--format", "json", "--report", str(tmp_path / f"s{k}"))
        assert r.exit_code == 0, r.output
        assert len(json.loads(r.stdout)["cases"]) == 1
        shards.append(str(tmp_path / f"s{k}"))
    joined = [arg for shard in shards for arg in ("--merge", shard)]
    merged = check(pack, *joined, "--format", "json", "--report", str(tmp_path / "merged"))
    assert merged.exit_code == 0, merged.output
    a, b = json.loads(whole.stdout), json.loads(merged.stdout)
    assert [(c["profile"], c["scene"], c["status"]) for c in a["cases"]] == \
        [(c["profile"], c["scene"], c["status"]) for c in b["cases"]]
    assert b["totals"] == a["totals"]
    for case in b["cases"]:
        for key in ("render", "golden", "diff", "flip"):
            assert (tmp_path / "merged" / case["paths"][key]).is_file()
    assert (tmp_path / "merged" / "index.html").is_file()
    # One shard failing fails the merge.
    (pack / "shaders" / "composite.fsh").write_text(_FSH % "0.2")
    assert check(pack, "--no-lint", "--shard", "1/2", "--report", shards[0]).exit_code == 1
    assert check(pack, *joined, "--report", str(tmp_path / "merged")).exit_code == 1
    bad = check(pack, "--merge", str(tmp_path), "--report", str(tmp_path / "m2"))
    assert bad.exit_code == 1 and "EP518" in bad.output
    assert check(pack, "--shard", "3/2").exit_code == 2
