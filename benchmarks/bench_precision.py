"""Stability at the extremes, per library function: every pure function of EnigmaDefault's `lib/`
and the engine pack's `include/` evaluated on the GPU at the extremes of its inputs (see
`tests/precision.py` for the domains), printed as a table: samples, NaN and infinite outputs, and
for the functions with a float64 reference the worst relative error and the input that gave it.
Asserts nothing (`tests/test_precision.py` does).

    python3 benchmarks/bench_precision.py [--samples 2000] [--pack default|engine|both]
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from bench_render import _import_paths  # noqa: E402

_import_paths()

import click  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

REPO = HERE.parent


@click.command()
@click.option("--samples", type=click.IntRange(10, 100000), default=2000, show_default=True)
@click.option("--pack", "which", type=click.Choice(["default", "engine", "both"]), default="both", show_default=True)
def main(samples, which) -> None:
    from enigma_runtime.context import create_context
    from enigma_runtime.scene import load_scene
    from enigma_runtime.uniforms import FrameState, frame_uniforms
    from precision import sweep

    ctx = create_context()
    frame = frame_uniforms(load_scene("extreme_far"), {"settings": {}, "shadow": {}}, (1920, 1080), FrameState()).values
    packs = []
    if which in ("default", "both"):
        root = REPO / "packs" / "EnigmaDefault"
        libs = sorted(f"lib/{p.name}" for p in (root / "shaders" / "lib").glob("*.glsl"))
        packs.append(("EnigmaDefault", root, libs, ["/include/settings.glsl", "/include/core.glsl"] + [f"/{x}" for x in libs]))
    if which in ("engine", "both"):
        root = REPO / "packs" / "engine"
        libs = sorted(f"include/{p.name}" for p in (root / "shaders" / "include").glob("*.glsl"))
        packs.append(("engine", root, libs, [f"/{x}" for x in libs]))
    console = Console(width=170)
    for name, root, libs, includes in packs:
        with tempfile.TemporaryDirectory() as tmp:
            rows = sweep(ctx, Path(tmp), root, libs, includes, frame, samples=samples)
        table = Table(title=f"{name}: {len(rows)} functions at their extremes, {samples} samples each "
                            f"({ctx.info['GL_RENDERER']}; frame: extreme_far)")
        for col in ("function", "file", "NaN", "inf", "worst rel. error vs float64", "at input"):
            table.add_column(col, justify="right" if col in ("NaN", "inf", "worst rel. error vs float64") else "left")
        for r in sorted(rows, key=lambda r: (-(r.worst_relative or -1), r.function.name)):
            rel = "-" if r.worst_relative is None else f"{r.worst_relative:.2e}"
            at = ", ".join(f"{v:.4g}" for v in r.worst_input) if r.worst_relative else ""
            table.add_row(r.function.signature[:70], r.function.file, str(r.nan), str(r.inf), rel, at[:44])
        console.print(table)
        nan = sum(1 for r in rows if r.nan)
        print(f"{name}: {nan} of {len(rows)} functions gave NaN; "
              f"{sum(1 for r in rows if r.inf)} gave infinities; "
              f"{sum(1 for r in rows if r.worst_relative is not None)} checked against float64, worst "
              f"{max((r.worst_relative for r in rows if r.worst_relative is not None), default=0):.2e}")


if __name__ == "__main__":
    main()
