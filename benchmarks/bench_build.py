"""Build benchmarks: cold, unchanged and one-header-edited builds across processes, N → 2N scaling,
peak memory, ``--help``; every time also in U. Prints tables; asserts nothing.

    python benchmarks/bench_build.py [--programs 400] [--depth 25] [--width 12] [--repeat 3]
                                     [--pack PATH …] [--json FILE]

Every build is `enigma-pack build` in a fresh interpreter (as an author runs it), timed by wall
clock with its peak RSS (``/usr/bin/time``-style, from ``wait4``):

- **cold**: an empty build cache (a new ``$ENIGMA_PACK_CACHE`` folder), so everything is computed and
  the cache is written; **cold, no cache**: ``--no-cache`` (nothing read or written);
- **unchanged**: the same build again (the whole build comes from the cache);
- **one header edited**: a line appended to one shared header, then a build (the stage tier reuses
  every stage whose include closure does not contain it); "re-flattened" is how many stages that is
  (counted from the include graph, the number ``tests/test_build_cache.py`` asserts);
- **watch: one header edited**: the same edit rebuilt as ``watch`` rebuilds it, in one process with
  the build cache of the build before (in memory: stages, and the include-subtree memo's entries);
- **N → 2N**: the synthetic pack with twice the program files, cold.

U is one run of ``python3 -c 'sum(i*i for i in range(10**7))'`` (min of 3, before and after), so
numbers from different days and loads compare. The synthetic pack: ``--programs`` program files
(vertex + fragment files count two) over ``--depth`` × ``--width`` guarded headers.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from synthetic_pack import generate  # noqa: E402
from units import measure_u  # noqa: E402


def run(args: list[str], env: dict) -> tuple[float, int, subprocess.CompletedProcess]:
    """Wall seconds and peak RSS (KiB) of one command in a child process."""
    t0 = time.perf_counter()
    p = subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    out, err = p.stdout.read(), p.stderr.read()
    p.stdout.close()
    p.stderr.close()
    p.returncode = os.waitstatus_to_exitcode(status)
    return wall, usage.ru_maxrss, subprocess.CompletedProcess(args, p.returncode, out, err)


def build_cmd(pack: Path, out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "enigma_pack", "build", str(pack), "-o", str(out), "--format", "concise", *extra]


def pick_header(pack: Path) -> tuple[str, int, int]:
    """The shared header included by the fewest stages (at least two), how many, and all stages."""
    from enigma_pack.build import resolve

    resolved, _ = resolve(pack)
    graph = resolved.graph
    stages = [p for pb in resolved.programs.values() for p in pb.entry_files.values() if p]
    counts: dict[str, int] = {}
    for s in stages:
        for f in graph.closure(s):
            if f != s and not f.startswith("engine:"):
                counts[f] = counts.get(f, 0) + 1
    shared = sorted((n, f) for f, n in counts.items() if n >= 2)
    n, header = shared[0] if shared else (0, "")
    return header, n, len(stages)


WATCH = r"""
import json, sys, time
from pathlib import Path
from enigma_pack.build import build_pack
from enigma_pack.resolve.cache import BuildCache
pack, out, header = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[1]) / sys.argv[3]
cache = BuildCache(incremental=True)
assert build_pack(pack, out, cache=cache).ok
original = header.read_bytes()
times = []
try:
    for i in range(int(sys.argv[4])):
        header.write_bytes(original + f"\n// watched edit {i} {time.time()}\n".encode())
        t0 = time.perf_counter()
        assert build_pack(pack, out, cache=cache).ok
        times.append(time.perf_counter() - t0)
finally:
    header.write_bytes(original)
print(json.dumps({"seconds": min(times)}))
"""


def bench_pack(label: str, pack: Path, repeat: int, tmp: Path, edit: bool = True) -> dict:
    env = dict(os.environ)
    env.pop("ENIGMA_PACK_NO_CACHE", None)
    # As an author's machine runs it: Python writes and reuses its bytecode caches.
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    out = tmp / f"out-{label}"
    rows: dict = {"pack": label}
    colds, rss = [], []
    for i in range(repeat):
        env["ENIGMA_PACK_CACHE"] = str(tmp / f"cache-{label}-{i}")
        wall, kib, r = run(build_cmd(pack, out), env)
        assert r.returncode == 0, r.stderr[-2000:]
        colds.append(wall)
        rss.append(kib)
    rows["cold"] = min(colds)
    rows["cold_rss_mib"] = max(rss) / 1024
    nocache = [run(build_cmd(pack, out, "--no-cache"), env)[0] for _ in range(repeat)]
    rows["cold_no_cache"] = min(nocache)
    unchanged = []
    for _ in range(repeat):
        wall, kib, r = run(build_cmd(pack, out), env)
        assert r.returncode == 0
        unchanged.append(wall)
    rows["unchanged"] = min(unchanged)
    if edit:
        header, n, total = pick_header(pack)
        rows["header"], rows["reflattened"], rows["stages"] = header, n, total
        edits = []
        path = pack / header
        original = path.read_bytes()
        try:
            for i in range(repeat):
                path.write_bytes(original + f"\n// edited {i} {time.time()}\n".encode())
                wall, kib, r = run(build_cmd(pack, out), env)
                assert r.returncode == 0
                edits.append(wall)
        finally:
            path.write_bytes(original)
        rows["edited"] = min(edits)
        # As `watch` rebuilds: one process, one build cache kept from the build before.
        _, _, r = run([sys.executable, "-c", WATCH, str(pack), str(tmp / f"watch-{label}"), header, str(repeat)], env)
        assert r.returncode == 0, r.stderr[-2000:]
        rows["watch_edited"] = json.loads(r.stdout.strip().splitlines()[-1])["seconds"]
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--programs", type=int, default=400)
    ap.add_argument("--depth", type=int, default=25)
    ap.add_argument("--width", type=int, default=12)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--pack", type=Path, action="append", default=[], help="a real pack to measure too")
    ap.add_argument("--no-scaling", action="store_true", help="skip the 2N synthetic pack")
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()

    console = Console(width=180)
    u_before = measure_u()
    tmp = Path(tempfile.mkdtemp(prefix="enigma-bench-build-"))
    results = []
    try:
        syn = generate(tmp / "synthetic", programs=a.programs, depth=a.depth, width=a.width)
        results.append(bench_pack(f"synthetic {a.programs}", syn, a.repeat, tmp))
        for p in a.pack:
            copy = tmp / p.name
            shutil.copytree(p, copy)  # the edit happens on a copy
            results.append(bench_pack(p.name, copy, a.repeat, tmp))
        if not a.no_scaling:
            syn2 = generate(tmp / "synthetic2", programs=2 * a.programs, depth=a.depth, width=a.width)
            results.append(bench_pack(f"synthetic {2 * a.programs}", syn2, a.repeat, tmp, edit=False))
        env = dict(os.environ)
        helps = [run([sys.executable, "-m", "enigma_pack", "--help"], env)[0] for _ in range(5)]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    u = min(u_before, measure_u())
    help_s = min(helps)

    t = Table(title=f"enigma-pack build, fresh interpreter per build, min of {a.repeat} (U = {u:.2f} s)")
    for col in ("pack", "cold s (U)", "cold --no-cache s (U)", "unchanged s (U, % cold)",
                "header edited s (U, % cold)", "watch: header edited s (% cold)", "re-flattened / stages",
                "peak RSS MiB"):
        t.add_column(col, justify="right")
    for r in results:
        cold = r["cold"]
        edited = (f"{r['edited']:.2f} ({r['edited'] / u:.1f} U, {100 * r['edited'] / cold:.0f} %)"
                  if "edited" in r else "—")
        t.add_row(r["pack"], f"{cold:.2f} ({cold / u:.1f} U)", f"{r['cold_no_cache']:.2f} ({r['cold_no_cache'] / u:.1f} U)",
                  f"{r['unchanged']:.2f} ({r['unchanged'] / u:.2f} U, {100 * r['unchanged'] / cold:.1f} %)", edited,
                  f"{r['watch_edited']:.2f} ({100 * r['watch_edited'] / cold:.0f} %)" if "watch_edited" in r else "—",
                  f"{r.get('reflattened', '—')} / {r.get('stages', '—')}", f"{r['cold_rss_mib']:.0f}")
    console.print(t)
    syn = [r for r in results if r["pack"].startswith("synthetic")]
    if len(syn) == 2:
        console.print(f"N → 2N program files: cold build ×{syn[1]['cold'] / syn[0]['cold']:.2f}, "
                      f"peak RSS ×{syn[1]['cold_rss_mib'] / syn[0]['cold_rss_mib']:.2f}")
    console.print(f"`enigma-pack --help`: {help_s:.3f} s ({help_s / u:.2f} U)")
    if a.json:
        a.json.write_text(json.dumps({"u": u, "help": help_s, "results": results}, indent=2))


if __name__ == "__main__":
    main()
