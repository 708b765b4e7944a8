"""Time limits: how soon after the limit a pass that does not end is stopped, and what the limit costs
a pack that is quick. Prints two tables; asserts nothing.

    python3 benchmarks/bench_timeout.py [--limit 1 --limit 2 --limit 5] [--size 320x180]

1. **Stop latency**: `render --timeout L`, `check --timeout L` and `bench --timeout L` on a pack whose
   composite pass takes minutes (~1e6 sines a pixel; the tests' pack). Wall time of the command,
   and wall − L − the same command's time on the pack with the pass made light (building, the child's
   start, the compile): what is left is how long the stop itself took past the limit.
2. **Overhead**: `check` of EnigmaDefault (two scenes, one profile, no lint) with the default limit
   (the frames in a child process, each pass finished before the next) against `--timeout 0`
   (in-process, as before limits existed).

Times also as multiples of U (benchmarks/units.py), measured in the same run.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "tests"))

import click  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402
from units import measure_u  # noqa: E402


def _heavy_source() -> str:
    from test_timeouts import HEAVY

    return HEAVY


def _cli(*args: str, cwd: Path) -> float:
    env = {**os.environ, "NO_COLOR": "1"}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "enigma_pack", *args], cwd=cwd, env=env, capture_output=True, timeout=900)
    return time.perf_counter() - t0


def _command(kind: str, pack: Path, tmp: Path, size: str, limit: float, profile: str) -> tuple[str, ...]:
    if kind == "render":
        return ("render", str(pack), "-o", str(tmp / "r.png"), "--size", size, "--profile", profile,
                "--timeout", f"{limit:g}")
    if kind == "check":
        return ("check", str(pack), "--no-lint", "--update-goldens", "--profile", profile, "--size", size,
                "--timeout", f"{limit:g}", "--report", str(tmp / "report"))
    return ("bench", str(pack), "--profile", profile, "--size", size, "--frames", "1", "--warmup", "0",
            "--timeout", f"{limit:g}", "--plot", str(tmp / "b.png"))


@click.command()
@click.option("--limit", "limits", type=float, multiple=True, default=(1.0, 2.0, 5.0), show_default=True)
@click.option("--size", default="320x180", show_default=True)
def main(limits, size) -> None:
    u = measure_u()
    console = Console(width=150)
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        pack = tmp / "pack"
        (pack / "shaders").mkdir(parents=True)
        (pack / "shaders" / "composite.fsh").write_text(_heavy_source())
        (pack / "shaders" / "shaders.properties").write_text("profile.SLOW=HEAVY\nprofile.FAST=!HEAVY\n")
        table = Table(title=f"Stop latency at {size} (U = {u:.2f} s)")
        for col in ("command", "limit s", "heavy: wall s", "light: wall s", "past the limit s", "past, U"):
            table.add_column(col, justify="left" if col == "command" else "right")
        for kind in ("render", "check", "bench"):
            light = min(_cli(*_command(kind, pack, tmp, size, 60, "FAST"), cwd=tmp) for _ in range(2))
            for limit in limits:
                heavy = _cli(*_command(kind, pack, tmp, size, limit, "SLOW"), cwd=tmp)
                past = heavy - limit - light
                table.add_row(kind, f"{limit:g}", f"{heavy:.2f}", f"{light:.2f}", f"{past:+.2f}", f"{past / u:+.2f}")
        console.print(table)

        over = Table(title=f"What the limit costs a quick pack: check of EnigmaDefault, 2 scenes, 160x90 (U = {u:.2f} s)")
        for col in ("limit", "wall s", "U"):
            over.add_column(col, justify="left" if col == "limit" else "right")
        for label, value in (("--timeout 0 (in-process)", "0"), ("default (60 s, child process)", None)):
            args = ["check", str(ROOT / "packs" / "EnigmaDefault"), "--no-lint", "--update-goldens",
                    "--scene", "default", "--scene", "sunset", "--profile", "HIGH", "--report", str(tmp / "ck"),
                    "--goldens", str(tmp / "goldens")]
            if value is not None:
                args += ["--timeout", value]
            wall = min(_cli(*args, cwd=tmp) for _ in range(3))
            over.add_row(label, f"{wall:.2f}", f"{wall / u:.2f}")
        console.print(over)


if __name__ == "__main__":
    main()
