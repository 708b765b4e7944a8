"""The front end's hot loops, each timed on its own (what profiling the builds of Photon and the
synthetic pack named), so a change to one shows in its own row. Prints a table; asserts nothing.

    python benchmarks/bench_hotloops.py [--pack PATH] [--repeat 5]

Rows (min of ``--repeat`` runs, in one process, also in U):

- file scan: ``cpp.scan.scan_lines`` over every file of the include graph (once per file per build);
- flatten: ``flatten_stage`` of every stage of the pack in-process, sharing the file scans (the
  preprocessor's line loop, conditionals, includes, expansion);
- glsl facts: ``glsl_scan.scan`` of every flattened stage (samplers, derivatives, discard);
- manifest assemble / encode: ``build_manifest`` (only the small part goes through
  ``core.manifest.normalise``'s JSON round trip; normalising all of it shown beside) and ``dumps``
  beside the standard library's ``json.dumps(indent=2)`` it replaces (the same text);
- pack digest: the whole-build key of the pack with an empty and with a warm stat index;
- store put / get: one entry of the size of the pack's manifest.
"""

from __future__ import annotations

import argparse
import json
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


def best_of(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def loops(pack: Path, repeat: int, tmp: Path) -> list[tuple[str, str, float]]:
    from enigma_pack.build import build_pack, open_source, resolve
    from enigma_pack.core import manifest as cm
    from enigma_pack.core.diagnostics import Diagnostics
    from enigma_pack.parse.ast import SourceLine
    from enigma_pack.resolve.cache import BuildStore
    from enigma_pack.resolve.cpp.scan import scan_lines
    from enigma_pack.resolve.flatten import flatten_stage
    from enigma_pack.resolve.glsl_scan import scan

    resolved, _ = resolve(pack)
    graph = resolved.graph
    files = {p: n.lines for p, n in graph.nodes.items()}
    stages = [(p, pb.stages[s]) for pb in resolved.programs.values() for s, p in pb.entry_files.items()
              if p and s in pb.stages]
    rows = []
    lines = {p: [SourceLine(t, p, i) for i, t in enumerate(ls, 1)] for p, ls in files.items()}
    rows.append(("file scan", f"{len(files)} files",
                 best_of(lambda: [scan_lines(v, True) for v in lines.values()], repeat)))

    def flatten_all():
        sources: dict = {}
        for path, _fs in stages:
            flatten_stage(path, graph, lambda p: files[p], {}, False, Diagnostics(), sources)

    rows.append(("flatten (in-process, shared scans)", f"{len(stages)} stages", best_of(flatten_all, max(1, repeat // 2))))
    rows.append(("glsl facts", f"{len(stages)} stages",
                 best_of(lambda: [scan("\n".join(fs.expanded)) for _, fs in stages], repeat)))
    built = build_pack(pack, tmp / "out", persist=False)
    data = built.manifest.data
    size = len(built.manifest.to_json_text())
    from enigma_pack.manifest.build import build_manifest

    rows.append(("manifest assemble (build_manifest)", f"{size / 1e6:.1f} MB",
                 best_of(lambda: build_manifest(resolved, lambda p: b""), repeat)))
    rows.append(("  … normalise of all of it (before)", f"{size / 1e6:.1f} MB", best_of(lambda: cm.normalise(data), repeat)))
    ordered = {"schema_version": data["schema_version"], **{k: data[k] for k in sorted(data) if k != "schema_version"}}
    rows.append(("manifest encode: dumps", f"{size / 1e6:.1f} MB", best_of(lambda: cm.dumps(data), repeat)))
    rows.append(("  … json.dumps(indent=2)", "(same text)",
                 best_of(lambda: json.dumps(ordered, indent=2, ensure_ascii=False) + "\n", repeat)))
    store = BuildStore(root=tmp / "cache")
    source = open_source(pack, Diagnostics())
    from enigma_pack.resolve.selection import Selection

    def cold_digest():
        for _, _, p in store.index.entries():
            p.unlink()
        store.key(source, Selection())

    rows.append(("pack digest, no stat index", f"{len(source.files())} files", best_of(cold_digest, repeat)))
    store.key(source, Selection())
    rows.append(("pack digest, stat index", f"{len(source.files())} files",
                 best_of(lambda: store.key(source, Selection()), repeat)))
    payload = built.manifest.to_json_text().encode()
    rows.append(("store put (raw)", f"{len(payload) / 1e6:.1f} MB", best_of(lambda: store.builds.put("ab" * 32, payload), repeat)))
    rows.append(("store get (raw)", f"{len(payload) / 1e6:.1f} MB", best_of(lambda: store.builds.get("ab" * 32), repeat)))
    rows.append(("store put (zlib)", f"{len(payload) / 1e6:.1f} MB", best_of(lambda: store.stages.put("ab" * 32, payload), repeat)))
    rows.append(("store get (zlib)", f"{len(payload) / 1e6:.1f} MB", best_of(lambda: store.stages.get("ab" * 32), repeat)))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pack", type=Path, action="append", default=[])
    ap.add_argument("--programs", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    u = measure_u()
    tmp = Path(tempfile.mkdtemp(prefix="enigma-hotloops-"))
    packs = [("synthetic", generate(tmp / "synthetic", programs=a.programs, depth=25, width=12))]
    packs += [(p.name, p) for p in a.pack]
    t = Table(title=f"front-end hot loops, min of {a.repeat} (U = {u:.2f} s)")
    for col in ("pack", "loop", "work", "ms", "U"):
        t.add_column(col, justify="right" if col in ("ms", "U") else "left")
    for name, pack in packs:
        for loop, work, s in loops(pack, a.repeat, tmp / name):
            t.add_row(name, loop, work, f"{1000 * s:.1f}", f"{s / u:.3f}")
    Console(width=140).print(t)


if __name__ == "__main__":
    main()
