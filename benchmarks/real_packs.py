"""Survey a folder of real shader packs: lint, build and render each one as an author would, and print a table.

Usage:
    python benchmarks/real_packs.py PACKS_DIR [--size 160x90] [--scene default --scene sunset ...]
        [--images DIR] [--json FILE] [--timeout 600]

Every subfolder of ``PACKS_DIR`` holding a ``shaders/`` folder (or a ``.zip``) is one pack. For each the
script runs the installed CLI in a child process — exactly what a pack author types:

* ``enigma-pack lint PACK --format json``: exit code, error and warning counts, and whether it ended in an
  internal error (exit 3 or a Python traceback: always our bug);
* ``enigma-pack build PACK -o …``: exit code, layout, programs and passes from the manifest;
* ``enigma-pack render PACK --scene S --check-finite`` per scene: exit code and a look at the PNG —
  *constant* (every pixel within 2/255 of the mean), *white* (more than 60 % of pixels brighter than
  240 in every channel), otherwise *ok*.

Times are wall seconds per stage (one run each; the machine, its load and U go in benchmarks/README.md).
Packs are fetched by hand and never committed.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image

SCENES = ("default", "sunset", "underwater", "rain")
WHITE_SHARE = 0.6


@dataclass
class StageRun:
    code: int
    seconds: float
    internal: bool = False
    detail: str = ""


@dataclass
class PackSurvey:
    name: str
    layout: str = "?"
    programs: int = 0
    passes: int = 0
    lint: StageRun | None = None
    lint_errors: int = 0
    lint_warnings: int = 0
    build: StageRun | None = None
    renders: dict[str, StageRun] = field(default_factory=dict)


def _cli() -> list[str]:
    exe = Path(sys.executable).with_name("enigma-pack")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "enigma_pack"]


def _run(argv: list[str], timeout: int) -> tuple[StageRun, str, str]:
    t0 = time.perf_counter()
    try:
        r = subprocess.run(_cli() + argv, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return StageRun(124, time.perf_counter() - t0, False, "timeout"), "", ""
    run = StageRun(r.returncode, time.perf_counter() - t0)
    run.internal = r.returncode == 3 or "Traceback (most recent call last)" in r.stderr
    tail = [ln for ln in r.stderr.splitlines() if ln.strip()]
    run.detail = tail[-1][:160] if r.returncode and tail else ""
    return run, r.stdout, r.stderr


def judge_image(path: Path) -> str:
    """``ok``, ``constant`` or ``white`` for a rendered PNG (see the module docstring)."""
    rgb = np.asarray(Image.open(path).convert("RGB"), dtype=np.float32)
    if np.abs(rgb - rgb.reshape(-1, 3).mean(axis=0)).max() <= 2.0:
        return "constant"
    if (rgb.min(axis=2) > 240).mean() > WHITE_SHARE:
        return "white"
    return "ok"


def survey(pack: Path, scenes: tuple[str, ...], size: str, work: Path, images: Path | None, timeout: int) -> PackSurvey:
    s = PackSurvey(pack.stem)
    s.lint, out, _ = _run(["lint", str(pack), "--format", "json"], timeout)
    try:
        diags = json.loads(out).get("diagnostics", []) if out.strip().startswith("{") else json.loads(out or "[]")
    except json.JSONDecodeError:
        diags = []
    s.lint_errors = sum(1 for d in diags if d.get("severity") == "error")
    s.lint_warnings = sum(1 for d in diags if d.get("severity") == "warning")
    build_dir = work / f"{s.name}-build"
    s.build, _, _ = _run(["build", str(pack), "-o", str(build_dir)], timeout)
    manifest = build_dir / "manifest.json"
    if manifest.is_file():
        data = json.loads(manifest.read_text(encoding="utf-8"))
        s.layout = data.get("pack", {}).get("layout", "?")
        s.programs, s.passes = len(data.get("programs", {})), len(data.get("passes", []))
    for scene in scenes:
        png = work / f"{s.name}-{scene}.png"
        run, _, _ = _run(["render", str(pack), "--scene", scene, "--size", size, "-o", str(png), "--check-finite"],
                         timeout)
        if png.is_file():
            verdict = judge_image(png)
            run.detail = verdict if run.code == 0 else f"{verdict}; {run.detail}"
            if images is not None:
                shutil.copy(png, images / png.name)
        s.renders[scene] = run
    return s


def _cell(run: StageRun | None) -> str:
    if run is None:
        return "-"
    mark = "INTERNAL" if run.internal else ("ok" if run.code == 0 else f"exit {run.code}")
    return f"{mark} {run.seconds:.1f}s"


def print_table(rows: list[PackSurvey], scenes: tuple[str, ...]) -> None:
    head = ["pack", "layout", "programs", "passes", "lint (errors/warnings)", "build", *scenes]
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join("---" for _ in head) + "|")
    for s in rows:
        lint = f"{_cell(s.lint)} ({s.lint_errors}/{s.lint_warnings})"
        renders = []
        for scene in scenes:
            r = s.renders.get(scene)
            renders.append("-" if r is None else f"{_cell(r)} {r.detail}".strip())
        print("| " + " | ".join([s.name, s.layout, str(s.programs), str(s.passes), lint, _cell(s.build), *renders]) + " |")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("packs", type=Path)
    ap.add_argument("--size", default="160x90")
    ap.add_argument("--scene", action="append", dest="scenes")
    ap.add_argument("--images", type=Path)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--timeout", type=int, default=600)
    ap.add_argument("--only", action="append", help="survey only packs with this folder name")
    args = ap.parse_args()
    scenes = tuple(args.scenes or SCENES)
    if args.images:
        args.images.mkdir(parents=True, exist_ok=True)
    packs = sorted(p for p in args.packs.iterdir()
                   if (p / "shaders").is_dir() or p.suffix == ".zip")
    if args.only:
        packs = [p for p in packs if p.name in args.only]
    rows = []
    with tempfile.TemporaryDirectory(prefix="enigma-real-packs-") as tmp:
        for pack in packs:
            print(f"... {pack.name}", file=sys.stderr, flush=True)
            rows.append(survey(pack, scenes, args.size, Path(tmp), args.images, args.timeout))
    print_table(rows, scenes)
    if args.json:
        args.json.write_text(json.dumps([asdict(r) for r in rows], indent=2), encoding="utf-8")
    return 1 if any(r.lint and r.lint.internal or r.build and r.build.internal for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
