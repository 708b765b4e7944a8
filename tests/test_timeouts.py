"""Time limits for GL work (enigma_pack.app.glworker): a pass that does not end is stopped and named,
in `render --timeout`, `check` (default limit; the next case goes on) and `bench --timeout`.

The heavy pass: ~1e6 sines a pixel. Mesa's llvmpipe caps every loop at 65535 iterations, so a truly
endless loop ends there; this one stays under the cap and takes minutes at these sizes (about 4 at
320x180 on two cores), a thousand times the 2-second limit. That the command ends with EP448 naming
the pass, rather than an image, is what shows the limit stopped it; how soon after the limit it
stops is measured by benchmarks/bench_timeout.py, not asserted here.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = """#version 330 core
uniform sampler2D colortex0;
in vec2 texcoord;
layout(location = 0) out vec4 color;
#define HEAVY // a switch: profile SLOW has it on, FAST off

void main() {
    vec4 c = texture(colortex0, texcoord);
    float x = c.r;
#ifdef HEAVY
    for (int i = 0; i < 60000; i++) {
        for (int k = 0; k < 16; k++) { x = fract(sin(x * 12.9898 + float(i + k)) * 43758.5453); }
    }
#endif
    color = c + x;
}
"""


@pytest.fixture
def heavy_pack(tmp_path, gl):  # `gl`: skip (or fail under ENIGMA_PACK_REQUIRE_GL) without a driver
    root = tmp_path / "pack"
    (root / "shaders").mkdir(parents=True)
    (root / "shaders" / "composite.fsh").write_text(HEAVY)
    (root / "shaders" / "shaders.properties").write_text("profile.SLOW=HEAVY\nprofile.FAST=!HEAVY\n")
    return root


def _main_line(root: Path) -> int:
    lines = (root / "shaders" / "composite.fsh").read_text().split("\n")
    return next(i for i, line in enumerate(lines, start=1) if line.startswith("void main"))


def _run(*args: str, cwd: Path, limit: float = 150) -> subprocess.CompletedProcess:
    env = {**os.environ, "NO_COLOR": "1", "COLUMNS": "200"}
    return subprocess.run([sys.executable, "-m", "enigma_pack", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=limit)


def test_render_timeout_stops_the_pass_and_names_it(heavy_pack, tmp_path):
    out = tmp_path / "frame.png"
    r = _run("render", str(heavy_pack), "-o", str(out), "--size", "320x180", "--timeout", "2", "--format", "concise",
             cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    line = _main_line(heavy_pack)
    assert f"shaders/composite.fsh:{line}:1: EP448 Pass `composite` did not finish within 2 s" in r.stderr, r.stderr
    assert not out.exists()


def test_render_without_a_limit_renders_in_process_and_with_one_the_same_image(heavy_pack, tmp_path):
    """A pack that is quick renders the same image with and without the child process."""
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    for png, extra in ((a, ()), (b, ("--timeout", "60"))):
        r = _run("render", str(heavy_pack), "-o", str(png), "--size", "64x36", "--profile", "FAST", *extra, cwd=tmp_path)
        assert r.returncode == 0, r.stderr
    assert a.read_bytes() == b.read_bytes()


def test_check_fails_the_case_that_overran_and_goes_on(heavy_pack, tmp_path):
    """Profile SLOW overruns (EP448 at its pass); profile FAST, checked after it, is rendered and recorded."""
    (heavy_pack / "enigma-check.yaml").write_text("profiles: [SLOW, FAST]\nsize: [320, 180]\ntimeout: 2\n")
    r = _run("check", str(heavy_pack), "--no-lint", "--update-goldens", "--format", "json", "--report",
             str(tmp_path / "report"), cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    results = json.loads(r.stdout)
    cases = {c["profile"]: c for c in results["cases"]}
    assert cases["SLOW"]["status"] == "ERROR" and cases["SLOW"]["code"] == "EP448", cases["SLOW"]
    assert "Pass `composite` did not finish within 2 s" in cases["SLOW"]["message"]
    assert cases["FAST"]["status"] == "WRITTEN", cases["FAST"]
    assert (heavy_pack / "goldens" / "FAST" / "default.png").is_file()
    assert not (heavy_pack / "goldens" / "SLOW").exists()


def test_check_timeout_option_overrides_the_file_and_zero_renders_in_process(heavy_pack, tmp_path):
    (heavy_pack / "enigma-check.yaml").write_text("profiles: [FAST]\nsize: [64, 36]\ntimeout: 0.001\n")
    # 1 ms cannot hold the compile: the file's limit fails the case …
    r = _run("check", str(heavy_pack), "--no-lint", "--update-goldens", "--format", "json", "--report",
             str(tmp_path / "r1"), cwd=tmp_path)
    assert r.returncode == 1 and json.loads(r.stdout)["cases"][0]["code"] == "EP448", r.stdout
    assert "Compiling the programs did not finish" in json.loads(r.stdout)["cases"][0]["message"]
    # … and `--timeout 0` (no limit: in-process) passes.
    r = _run("check", str(heavy_pack), "--no-lint", "--update-goldens", "--timeout", "0", "--format", "json",
             "--report", str(tmp_path / "r2"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["cases"][0]["status"] == "WRITTEN"


def test_check_timeout_in_the_file_must_be_seconds(heavy_pack, tmp_path, runner):
    from enigma_pack.cli import main

    (heavy_pack / "enigma-check.yaml").write_text("profiles: [FAST]\ntimeout: soon\n")
    r = runner.invoke(main, ["check", str(heavy_pack), "--no-lint", "--format", "concise", "--report",
                             str(tmp_path / "r")])
    assert r.exit_code == 1
    assert "enigma-check.yaml:2:10:" in r.stderr and "`timeout` must be seconds" in r.stderr, r.stderr


def test_bench_timeout_stops_the_run_and_leaves_no_temporary_files(heavy_pack, tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env_tmp = {"TMPDIR": str(tmp)}
    r = subprocess.run([sys.executable, "-m", "enigma_pack", "bench", str(heavy_pack), "--profile", "SLOW",
                        "--size", "320x180", "--frames", "1", "--warmup", "0", "--timeout", "2", "--plot",
                        str(tmp_path / "b.png"), "--format", "concise"],
                       cwd=tmp_path, env={**os.environ, "NO_COLOR": "1", **env_tmp}, capture_output=True, text=True,
                       timeout=150)
    assert r.returncode == 1, r.stderr
    line = _main_line(heavy_pack)
    assert f"shaders/composite.fsh:{line}:1: EP448 Pass `composite` did not finish within 2 s; the bench run " \
           f"was stopped" in r.stderr, r.stderr
    assert list(tmp.iterdir()) == [], "the ended child left files behind"


def _segfault_in_a_pass(watch, send) -> None:
    watch.arm("composite2", "composite2")
    os.kill(os.getpid(), signal.SIGSEGV)


def test_a_child_that_dies_is_reported_with_the_pass_it_was_in():
    """A driver crash (here a real SIGSEGV of the child) is EP449 with the pass, not the end of us."""
    from enigma_pack.app.glworker import call_limited, died_diagnostic
    from enigma_pack.core.diagnostics import Diagnostics

    outcome = call_limited(_segfault_wrapper, (), 30)
    assert outcome[0] == "died" and outcome[1] == ("composite2", "composite2"), outcome
    assert outcome[3] == -signal.SIGSEGV
    diags = Diagnostics()
    died_diagnostic(diags, outcome[2], outcome[1], outcome[3])
    assert diags.errors[0].code == "EP449"
    assert "signal 11" in diags.errors[0].message and "pass `composite2`" in diags.errors[0].message


def _segfault_wrapper(watch, send) -> None:
    _segfault_in_a_pass(watch, send)


def test_watch_preview_past_the_limit_fails_and_the_next_save_renders(heavy_pack, tmp_path):
    """The watch's preview child is ended past the limit; the next rebuild gets a fresh one and renders.
    `watch --once` with a preview that overran is exit 1."""
    from enigma_pack.app.render import RenderFailure
    from enigma_pack.app.watch import Watcher

    r = _run("watch", str(heavy_pack), "--once", "--render", str(tmp_path / "p.png"), "--size", "320x180",
             "--timeout", "2", "--format", "concise", cwd=tmp_path)
    assert r.returncode == 1 and "EP448 Pass `composite` did not finish within 2 s" in r.stderr, r.stderr
    w = Watcher(heavy_pack, timeout=2, settle=0)
    try:
        assert w.start().ok
        first = w.preview((320, 180))
        assert first.failure is RenderFailure.TIMEOUT
        assert [d.code for d in first.diagnostics] == ["EP448"]
        src = heavy_pack / "shaders" / "composite.fsh"
        src.write_text(src.read_text().replace("#define HEAVY //", "//#define HEAVY //"))
        os.utime(src, (1, 1))  # a new stamp whatever the clock's resolution
        ev = w.poll()
        assert ev is not None and ev.ok
        second = w.preview((64, 36))
        assert second.ok and second.image.shape == (36, 64, 4)
    finally:
        w.close()
