"""Mipmap benchmark: the compute generator (each filter) against glGenerateMipmap on one texture.

    python benchmarks/bench_mipmaps.py [--size 1920x1080] [--format RGBA16F] [--repeat 20]

Prints a table of milliseconds per full chain (median over ``--repeat`` runs after one warm-up);
asserts nothing. Timer queries measure where the driver supports them; llvmpipe's return no value
through moderngl, so there the table falls back to wall-clock time around ``glFinish`` (and says so).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "runtime"))

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402


# A timer query that did not run reads as 0xFFFFFFFF ns through moderngl (llvmpipe does that).
_INVALID_NS = 0xFFFFFFFF


def _timed(ctx, fn, repeat: int) -> tuple[list[float] | None, list[float]]:
    """Milliseconds per call of ``fn``: by GL timer query (None when a query gave no value) and by
    wall clock around ``glFinish``."""
    fn()  # warm-up: shader compile, level allocation
    ctx.finish()
    gpu: list[float] | None = []
    wall = []
    for _ in range(repeat):
        query = ctx.query(time=True)
        start = time.perf_counter()
        with query:
            fn()
        ctx.finish()
        wall.append((time.perf_counter() - start) * 1e3)
        ns = int(query.elapsed)
        if gpu is not None and 0 < ns < _INVALID_NS:
            gpu.append(ns / 1e6)
        else:
            gpu = None
    return gpu, wall


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--format", default="RGBA16F", choices=["RGBA8", "RGBA16F", "RGBA32F"])
    parser.add_argument("--repeat", type=int, default=20)
    args = parser.parse_args(argv)
    w, h = (int(v) for v in args.size.lower().split("x"))

    from enigma_runtime.context import create_context
    from enigma_runtime.formats import layout_for
    from enigma_runtime.mipmaps import FILTERS, MipmapGenerator, mip_sizes

    ctx = create_context()
    layout = layout_for(args.format)
    data = np.random.default_rng(0).random((h, w, 4)).astype(np.float32)
    tex = ctx.texture((w, h), 4, data.tobytes(), dtype="f4")
    if layout.dtype != "f4":
        tex.release()
        payload = (data * 255).astype(np.uint8) if layout.dtype == "f1" else data.astype(np.float16)
        tex = ctx.texture((w, h), 4, payload.tobytes(), dtype=layout.dtype)
    generator = MipmapGenerator(ctx)

    measured = [("glGenerateMipmap", *_timed(ctx, tex.build_mipmaps, args.repeat))]
    for name in FILTERS:
        measured.append((f"compute {name}", *_timed(ctx, lambda name=name: generator.generate(tex, layout, name),
                                                      args.repeat)))
    info = ctx.info
    renderer = info.get("GL_RENDERER", "?")
    # llvmpipe answers timer queries around compute dispatches with ~0 ns: compare like with like.
    use_timer = all(gpu is not None for _n, gpu, _w in measured) and "llvmpipe" not in renderer.lower()
    rows = [(name, gpu if use_timer else wall) for name, gpu, wall in measured]
    method = "GL timer queries" if use_timer else "wall clock around glFinish (timer queries unusable here)"

    table = Table(title=f"Mip chain of {w}x{h} {args.format} ({len(mip_sizes((w, h)))} levels) on {renderer}; "
                        f"{method}")
    table.add_column("method")
    table.add_column("median ms", justify="right")
    table.add_column("min ms", justify="right")
    table.add_column("vs glGenerateMipmap", justify="right")
    base = statistics.median(rows[0][1])
    for name, times in rows:
        med = statistics.median(times)
        table.add_row(name, f"{med:.3f}", f"{min(times):.3f}", f"{med / base:.2f}x" if base > 0 else "-")
    Console(width=120).print(table)
    generator.release()
    tex.release()
    ctx.release()


if __name__ == "__main__":
    main()
