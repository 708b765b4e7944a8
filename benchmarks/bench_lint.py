"""Lint benchmarks: cold vs warm lint of a large pack, and the overhead of lint over a bare loop that
compiles the same flattened sources with moderngl (goal ≤ 1.5×). Prints a table; asserts nothing.

    python benchmarks/bench_lint.py [--programs 200] [--pack PATH ...]

Each measurement runs in a fresh interpreter (Mesa reads its environment once per process, and the
lint driver disables Mesa's shader cache there, so the bare loop does too).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from synthetic_pack import generate  # noqa: E402
from units import measure_u  # noqa: E402

BARE = r"""
import json, os, sys, time
os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
os.environ.setdefault("MESA_GL_VERSION_OVERRIDE", "4.6COMPAT")
os.environ.setdefault("MESA_GLSL_VERSION_OVERRIDE", "460")
import moderngl
from pathlib import Path
out = Path(sys.argv[1])
m = json.loads((out / "manifest.json").read_text())
t0 = time.perf_counter()
ctx = moderngl.create_standalone_context(backend="egl")
n = 0
for key, prog in m["programs"].items():
    src = {s: (out / v["path"]).read_text() for s, v in prog["stages"].items()}
    try:
        if "compute" in src:
            ctx.compute_shader(src["compute"]).release()
        else:
            ctx.program(vertex_shader=src["vertex"], fragment_shader=src["fragment"], geometry_shader=src.get("geometry")).release()
    except Exception:
        pass
    n += 1
print(json.dumps({"seconds": time.perf_counter() - t0, "programs": n}))
"""

LINT = r"""
import json, sys, time
t0 = time.perf_counter()
from enigma_pack.lint.run import LintOptions, lint_pack
r = lint_pack(sys.argv[1], LintOptions(cache_dir=sys.argv[2]))
print(json.dumps({"seconds": time.perf_counter() - t0, "programs": r.programs, "compiled": r.compiled,
                  "cached": r.cached, "errors": len(r.errors), "timings": r.timings}))
"""


def run(code: str, *args: str, cache: Path | None = None) -> dict:
    """Run ``code`` in a fresh interpreter; ``cache`` is its on-disk cache folder (build and driver)."""
    env = dict(os.environ)
    env.pop("ENIGMA_PACK_NO_CACHE", None)
    if cache is not None:
        env["ENIGMA_PACK_CACHE"] = str(cache)
    r = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env)
    if r.returncode != 0:
        raise SystemExit(r.stderr[-3000:])
    return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--programs", type=int, default=200)
    ap.add_argument("--pack", action="append", default=[], help="extra real packs to measure")
    a = ap.parse_args()
    from enigma_pack.build import build_pack

    u0 = measure_u()
    tmp = Path(tempfile.mkdtemp(prefix="enigma-bench-lint-"))
    packs = [("synthetic", generate(tmp / "synthetic", programs=a.programs))]
    packs += [(Path(p).name, Path(p)) for p in a.pack]
    t = Table(title="enigma-pack lint vs a bare moderngl compile loop (fresh process each, llvmpipe)")
    for col in ("pack", "programs", "bare compile loop (s)", "lint cold (s)", "of which front end / rules / driver (s)",
                "lint warm (s)", "compiled warm", "whole lint / bare", "driver stage / bare", "goal ≤ 1.5×"):
        t.add_column(col, justify="right")
    rows_u: list[tuple[str, float, float]] = []
    for name, pack in packs:
        out = tmp / f"out-{name}"
        res = build_pack(pack, out, persist=False)
        if res.manifest is None:
            print(f"{name}: build failed, skipped")
            continue
        bare = run(BARE, str(out))
        cache = tmp / f"cache-{name}"
        # cold: empty driver and build caches; warm: both as the cold run left them
        cold = run(LINT, str(pack), str(cache / "driver-results"), cache=cache)
        warm = run(LINT, str(pack), str(cache / "driver-results"), cache=cache)
        ratio = cold["seconds"] / bare["seconds"]
        rows_u.append((name, cold["seconds"], warm["seconds"]))
        tm = cold["timings"]
        dratio = tm["driver"] / bare["seconds"]
        t.add_row(name, str(bare["programs"]), f"{bare['seconds']:.2f}", f"{cold['seconds']:.2f}",
                  f"{tm['front_end']:.2f} / {tm['rules']:.2f} / {tm['driver']:.2f}", f"{warm['seconds']:.2f}",
                  str(warm["compiled"]), f"{ratio:.2f}×", f"{dratio:.2f}×",
                  f"whole: {'yes' if ratio <= 1.5 else 'no'}, driver: {'yes' if dratio <= 1.5 else 'no'}")
    u = min(u0, measure_u())
    t.title += f" (U = {u:.2f} s, min of 3 before and after)"
    t.caption = "; ".join(f"{name}: cold {c / u:.1f} U, warm {w / u:.1f} U" for name, c, w in rows_u)
    Console(width=200).print(t)
    print("cold = empty driver and build caches (front end + rules + every compile); "
          "warm = unchanged pack: nothing compiled, no stage preprocessed")


if __name__ == "__main__":
    main()
