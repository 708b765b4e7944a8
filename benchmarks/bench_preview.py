"""The CPU preview: `enigma-pack render` at 320×180 on llvmpipe, as an author or a CI job runs it,
with every cache empty and again. Prints a table with U measured in the same run; asserts nothing.

    python benchmarks/bench_preview.py [--repeat 3] [--pack PATH …] [--size 320x180]

Each render is the whole command in a fresh interpreter (imports, build, meshes, compiles, the
frames, the PNG), timed by wall clock. **Empty caches** means a new ``$XDG_CACHE_HOME`` (and
``$ENIGMA_PACK_CACHE``) per run: no build cache, no mesh cache, no Mesa shader cache; **again** is the
same render right after, with the caches that run left. Rows: EnigmaDefault's default scene and
profile, the ULTRA ``showcase_noon_water`` scene, and each ``--pack`` (a large public pack) both
with its automatic warm-up (``--warmup auto``: until the image settles) and with none (its first
frame). U is one run of ``python3 -c 'sum(i*i for i in range(10**7))'``, min of 3 before and after.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from units import measure_u  # noqa: E402


def render(args: list[str], cache: Path, out: Path, helpers: bool = True) -> float:
    env = dict(os.environ)
    for name in ("ENIGMA_PACK_NO_CACHE", "PYTHONDONTWRITEBYTECODE", "MESA_SHADER_CACHE_DISABLE", "MESA_SHADER_CACHE_DIR",
                 "MESA_GLSL_CACHE_DIR"):
        env.pop(name, None)
    env["XDG_CACHE_HOME"] = str(cache)
    env.pop("ENIGMA_PACK_COMPILE_AHEAD", None)
    if not helpers:
        env["ENIGMA_PACK_COMPILE_AHEAD"] = "0"
    env["ENIGMA_PACK_CACHE"] = str(cache / "enigma-pack")
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "enigma_pack", "render", *args, "-o", str(out), "--format", "concise"],
                       env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"render {' '.join(args)} failed:\n{r.stderr[-2000:]}")
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--size", default="320x180")
    ap.add_argument("--pack", type=Path, action="append", default=[], help="a large public pack to measure too")
    ap.add_argument("--helpers", choices=("on", "off", "both"), default="on",
                    help="compile-ahead helper processes (both: each row with and without, interleaved)")
    a = ap.parse_args()
    cases = [
        ("EnigmaDefault, default scene", ["--size", a.size]),
        ("EnigmaDefault ULTRA, showcase_noon_water",
         ["--size", a.size, "--profile", "ULTRA", "--scene", str(ROOT / "runtime" / "scenes" / "showcase_noon_water.yaml")]),
    ]
    for p in a.pack:
        cases.append((f"{p.name}, warm-up auto", [str(p), "--size", a.size]))
        cases.append((f"{p.name}, first frame (--warmup 0)", [str(p), "--size", a.size, "--warmup", "0"]))
    u0 = measure_u()
    tmp = Path(tempfile.mkdtemp(prefix="enigma-bench-preview-"))
    rows = []
    modes = {"on": [True], "off": [False], "both": [True, False]}[a.helpers]
    try:
        for label, args in cases:
            empty = {m: [] for m in modes}
            again = {m: [] for m in modes}
            for i in range(a.repeat):
                for helpers in modes:  # interleaved, so a change of load hits both alike
                    cache = tmp / f"cache-{len(rows)}-{i}-{helpers}"
                    empty[helpers].append(render(args, cache, tmp / "out.png", helpers))
                    again[helpers].append(render(args, cache, tmp / "out.png", helpers))
                    shutil.rmtree(cache, ignore_errors=True)
            for helpers in modes:
                name = label if helpers or a.helpers == "off" else f"{label}, no helpers"
                e, g = empty[helpers], again[helpers]
                rows.append((name, min(e), max(e), min(g), max(g)))
                print(f"{name}: empty {min(e):.2f} s, again {min(g):.2f} s", file=sys.stderr, flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    u = min(u0, measure_u())
    t = Table(title=f"enigma-pack render at {a.size}, llvmpipe, fresh interpreter per render, "
                    f"min–max of {a.repeat} (U = {u:.2f} s)")
    for col in ("render", "caches empty s", "caches empty U", "again s", "again U"):
        t.add_column(col, justify="right" if col != "render" else "left")
    for label, e0, e1, g0, g1 in rows:
        t.add_row(label, f"{e0:.2f}–{e1:.2f}", f"{e0 / u:.1f}–{e1 / u:.1f}", f"{g0:.2f}–{g1:.2f}",
                  f"{g0 / u:.1f}–{g1 / u:.1f}")
    Console(width=160).print(t)


if __name__ == "__main__":
    main()
