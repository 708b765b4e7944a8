"""Fullscreen-pass benchmark: GPU time per pass of a pack rendered with fragment and compute-lowered passes.

    python benchmarks/bench_lowering.py [PACK] [--size 1920x1080] [--frames 10]

Builds PACK (default: the flagship pack, else the engine pack), renders it with
``fullscreen="fragment"`` and ``fullscreen="compute"`` and prints the median GPU milliseconds of
every fullscreen pass in both modes (timer queries; a warm-up frame first), plus the largest pixel
difference between the two images. Asserts nothing. llvmpipe's timer queries return no value, so
there the table is empty (compare wall-clock frame times instead, printed below it).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table


def main(argv: list[str] | None = None) -> None:
    from enigma_pack.build import build_pack
    from enigma_pack.app.options import default_pack, parse_size
    from enigma_pack.core.manifest import load
    from enigma_runtime.context import create_context
    from enigma_runtime.debug import render_frames
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("pack", nargs="?", type=Path)
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--frames", type=int, default=10)
    args = parser.parse_args(argv)
    size = parse_size(args.size)
    pack = args.pack or default_pack()
    console = Console(width=120)

    with tempfile.TemporaryDirectory() as tmp:
        result = build_pack(pack, Path(tmp) / "build")
        if not result.ok:
            console.print(f"{pack} does not build: {[d.concise() for d in result.errors][:3]}")
            sys.exit(1)
        manifest = load(Path(tmp) / "build")
        ctx = create_context()
        scene = load_scene(None)
        timings, images, walls, report = {}, {}, {}, {}
        for mode in ("fragment", "compute"):
            pipe = Pipeline.from_manifest(manifest, Path(tmp) / "build", ctx, size, fullscreen=mode)
            render_frames(pipe, scene, 1)  # scene meshes, atlas, first compiles
            start = time.perf_counter()
            images[mode] = render_frames(pipe, scene, args.frames, timings=True)
            walls[mode] = (time.perf_counter() - start) * 1e3 / (args.frames + 1)
            timings[mode] = dict(pipe.last_timings or {})
            report[mode] = {e.pass_id: e for e in pipe.lowering_report()}
            pipe.release()

    table = Table(title=f"{pack.name} at {size[0]}x{size[1]} on {ctx.info.get('GL_RENDERER', '?')} (GPU ms, median)")
    for column in ("pass", "fragment", "compute", "speed-up", "lowered"):
        table.add_column(column, justify="left" if column in ("pass", "lowered") else "right")
    fullscreen = [p["id"] for p in manifest["passes"] if p.get("kind") == "fullscreen"]
    totals = {"fragment": 0.0, "compute": 0.0}
    for pid in fullscreen:
        f, c = timings["fragment"].get(pid), timings["compute"].get(pid)
        entry = report["compute"].get(pid)
        for mode, value in (("fragment", f), ("compute", c)):
            totals[mode] += value or 0.0
        speed = f"{f / c:.1f}x" if f and c else "-"
        table.add_row(pid, f"{f:.3f}" if f is not None else "-", f"{c:.3f}" if c is not None else "-", speed,
                      "yes" if entry and entry.mode == "compute" else f"no: {entry.reason if entry else '?'}")
    table.add_row("all fullscreen", f"{totals['fragment']:.3f}", f"{totals['compute']:.3f}",
                  f"{totals['fragment'] / totals['compute']:.1f}x" if totals["compute"] else "-", "")
    console.print(table)
    diff = int(np.abs(images["fragment"].astype(int) - images["compute"].astype(int)).max())
    console.print(f"wall clock per frame: fragment {walls['fragment']:.1f} ms, compute {walls['compute']:.1f} ms; "
                  f"largest pixel difference {diff}/255")
    ctx.release()


if __name__ == "__main__":
    main()
