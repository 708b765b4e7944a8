"""Build benchmarks: cold vs warm build of a large synthetic pack, incremental rebuild after touching
one shared header, and scaling from N to 2N files. Prints tables; asserts nothing.

    python benchmarks/bench_build.py [--programs 200] [--repeat 3]

"cold" runs `enigma-pack build` in a fresh interpreter (imports, grammar loading, no cache);
"warm" repeats the build in one process without a cache (parsers and imports loaded);
"incremental" rebuilds with a BuildCache after touching one header (bottom of the tree → every
program) or one leaf header (few programs).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from synthetic_pack import generate  # noqa: E402

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402


def timed(fn, repeat: int) -> tuple[float, float]:
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), min(ts)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--programs", type=int, default=200)
    ap.add_argument("--depth", type=int, default=8)
    ap.add_argument("--width", type=int, default=12)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()

    from enigma_pack.build import build_pack
    from enigma_pack.resolve.cache import BuildCache

    console = Console(width=170)
    tmp = Path(tempfile.mkdtemp(prefix="enigma-bench-"))
    rows = []
    for n in (a.programs, 2 * a.programs):
        pack = generate(tmp / f"pack{n}", programs=n, depth=a.depth, width=a.width)
        files = sum(1 for p in (pack / "shaders").rglob("*") if p.is_file())
        out = tmp / f"out{n}"

        def cold():
            r = subprocess.run(
                [sys.executable, "-m", "enigma_pack", "build", str(pack), "-o", str(out), "--format", "concise"],
                capture_output=True, text=True,
            )
            assert r.returncode == 0, r.stderr[-2000:]

        def warm():
            res = build_pack(pack, out)
            assert res.ok, [d.concise() for d in res.errors][:5]

        cold_t = timed(cold, a.repeat)
        warm()  # load parsers once
        warm_t = timed(warm, a.repeat)

        cache = BuildCache()
        res = build_pack(pack, out, cache=cache)
        programs = len(res.manifest.data["programs"])
        stages = sum(len(p["stages"]) for p in res.manifest.data["programs"].values())

        def touch(rel: str):
            p = pack / "shaders" / rel
            p.write_text(p.read_text() + "// touched\n")

        inc = {}
        for label, rel in (("bottom header (all programs)", "lib/common.glsl"), ("top header (few programs)", "lib/l0_0.glsl")):
            ts = []
            reflattened = []
            for _ in range(a.repeat):
                touch(rel)
                cache.stats.reset()
                t0 = time.perf_counter()
                r = build_pack(pack, out, cache=cache)
                ts.append(time.perf_counter() - t0)
                assert r.ok
                reflattened.append(cache.stats.misses)
            inc[label] = (statistics.median(ts), reflattened[-1])
        rows.append((n, files, programs, stages, cold_t, warm_t, inc))

    t = Table(title=f"enigma-pack build — synthetic pack (depth {a.depth}, width {a.width}), median of {a.repeat}")
    for col in ("program files", "pack files", "programs", "stages", "cold (s)", "warm (s)",
                "touch bottom header (s / re-flattened)", "touch top header (s / re-flattened)"):
        t.add_column(col, justify="right")
    for n, files, programs, stages, cold_t, warm_t, inc in rows:
        (b_t, b_n), (l_t, l_n) = inc.values()
        t.add_row(str(n), str(files), str(programs), str(stages), f"{cold_t[0]:.2f}", f"{warm_t[0]:.2f}",
                  f"{b_t:.2f} / {b_n}", f"{l_t:.2f} / {l_n}")
    console.print(t)
    if len(rows) == 2:
        (n1, f1, p1, s1, *_r1), (n2, f2, p2, s2, *_r2) = rows
        w1, w2 = rows[0][5][0], rows[1][5][0]
        console.print(
            f"scaling N→2N program files: pack files ×{f2 / f1:.2f}, flattened stages ×{s2 / s1:.2f}, "
            f"warm build time ×{w2 / w1:.2f} (≈ linear in flattened stages: ×{(w2 / w1) / (s2 / s1):.2f} per stage)"
        )


if __name__ == "__main__":
    main()
