"""`enigma-pack bench`: every quality profile of a pack on a scene set (:mod:`enigma_pack.app.bench`)
turned into per-pass GPU times, a speed/accuracy table and a trade-off plot."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import click
from rich.table import Table

from .. import console
from ..app.bench import (
    PIXEL_TOL,
    BenchFailure,
    BenchResult,
    bench_limited,
    bench_pack,
    profile_label,
    write_outputs,
)
from ..app.bench_variants import parse_sweep
from ..app.options import default_pack
from .common import (
    NO_CACHE_OPT,
    WARNINGS_OPT,
    command,
    defines_option,
    exit_status,
    fail,
    output_format,
    progress_bar,
    report,
    size_option,
)

__all__ = ["bench"]

#: Failures printed as ``bench failed: …`` after the diagnostics, before any table.
_BEFORE_MEASURING = (BenchFailure.NO_SCENE, BenchFailure.AMBIGUOUS_SCENES, BenchFailure.NO_REFERENCE,
                     BenchFailure.NO_GL, BenchFailure.PIPELINE, BenchFailure.TIMEOUT)


@command("bench")
@click.argument("pack", required=False, type=click.Path(exists=True, path_type=Path))
@click.option("--scene", "scene_specs", multiple=True, metavar="NAME|FILE",
              help="Scene to render (repeatable; default: the default scene).")
@click.option("--profile", "profiles", multiple=True, metavar="NAME",
              help="Profile to measure (repeatable; default: every `profile.*` of the pack).")
@click.option("--size", "size", metavar="WxH", callback=size_option, help="Frame size (default 320x180).")
@click.option("--frames", type=click.IntRange(1, 100), default=3, show_default=True,
              help="Measured frames per profile and scene; pass times are their medians.")
@click.option("--warmup", type=click.IntRange(0, 100), default=1, show_default=True,
              help="Untimed frames first (with 0, drivers that compile shaders at first draw, like llvmpipe, "
                   "time the compilation too).")
@click.option("--reference", metavar="NAME|converged",
              help="What the images are compared with: a measured profile, or `converged` (the richest "
                   "profile with every sample count at its maximum, supersampled, accumulated over frames when "
                   "the image moves). Default: the richest measured — most effects on, then samples (the base with --ablate).")
@click.option("--supersample", type=click.IntRange(1, 4), default=2, show_default=True,
              help="Supersampling factor per axis of the converged reference.")
@click.option("--accumulate", type=click.IntRange(1, 64), default=None,
              help="Frames the converged reference averages (default: 8 when the image moves per frame, else 1).")
@click.option("--sweep", "sweep", metavar="OPTION=V1,V2,…",
              help="Measure one option at each value on the base profile (--profile, at most one) and draw its curve.")
@click.option("--ablate", "ablate", multiple=True, metavar="OPTION",
              help="Turn one effect (a boolean option) off on the base profile: its cost and its contribution "
                   "(repeatable; each effect off on its own).")
@click.option("--method", type=click.Choice(["auto", "query", "sync"]), default="auto", show_default=True,
              help="query: GL timer queries; sync: finish each pass and take wall time; auto: sync on a CPU "
                   "rasteriser, query on a GPU.")
@click.option("--fullscreen", type=click.Choice(["auto", "fragment", "compute"]), default="auto", show_default=True,
              help="Run eligible fullscreen passes as compute dispatches (auto: on NVIDIA only).")
@click.option("--clear", "clear", type=click.Choice(["auto", "framebuffer", "teximage", "compute"]), default="auto",
              show_default=True, help="How per-frame clears are issued: glClear on a framebuffer, glClearTexImage, "
                                      "or a compute dispatch (auto: the fastest measured on this driver).")
@click.option("-D", "defines", multiple=True, metavar="NAME=VALUE", help="Set an option on top of every profile.")
@click.option("--timeout", "timeout", type=click.FloatRange(min=0), default=0, show_default=True, metavar="SECONDS",
              help="Stop the run when the compile or any one pass takes longer than this, naming it (EP448, "
                   "exit 1); each pass is then finished before the next (frame wall times hold the gaps). "
                   "0: no limit.")
@click.option("--plot", "plot", type=click.Path(dir_okay=False, path_type=Path), default=Path("bench.png"),
              show_default=True, help="Trade-off plot (frame ms against error vs the reference) to write.")
@click.option("--images", "images_dir", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Also write every render and DIR/sheet.png (profiles × scenes).")
@click.option("--json", "json_out", type=click.Path(dir_okay=False, path_type=Path), metavar="FILE",
              help="Write every number as JSON.")
@click.option(
    "--format", "fmt", type=click.Choice(["full", "concise", "json", "github"]), default=None,
    help="Diagnostic format (default: full on a terminal, concise otherwise).",
)
@NO_CACHE_OPT
@WARNINGS_OPT
def bench(pack: Path | None, scene_specs, profiles, size, frames, warmup, reference, supersample, accumulate, sweep,
          ablate, method, fullscreen, clear, defines, timeout, plot, images_dir, json_out, fmt, show_warnings) -> None:
    fmt = output_format(fmt)
    pack = pack or default_pack()
    parsed_defines = defines_option(defines)
    parsed_sweep = None
    if sweep is not None:
        try:
            parsed_sweep = parse_sweep(sweep)
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--sweep") from None
    if (parsed_sweep or ablate) and len(profiles) > 1:
        raise click.UsageError("--sweep and --ablate change one base profile: give at most one --profile")
    if parsed_sweep and ablate:
        raise click.UsageError("--sweep and --ablate cannot be combined")
    err = console.stderr()
    with progress_bar(err, styled=False) as progress:
        task = progress.add_task("bench", total=None)

        def step(profile, scene):
            progress.update(task, advance=1, description=f"{profile_label(profile)} · {scene}")

        def total(n: int) -> None:
            progress.update(task, total=n)

        kwargs = dict(frames=frames, warmup=warmup, method=method, reference=reference, defines=parsed_defines,
                      fullscreen=fullscreen, clear=clear, sweep=parsed_sweep, ablate=tuple(ablate),
                      supersample=supersample, accumulate=accumulate)
        if timeout:
            outcome = bench_limited(timeout, step, total, pack=pack, scene_specs=tuple(scene_specs),
                                    profiles=tuple(profiles), size=size, **kwargs)
        else:
            outcome = bench_pack(pack, tuple(scene_specs), tuple(profiles), size, on_case=step, on_start=total,
                                 **kwargs)
    diags, result = outcome.diagnostics, outcome.result
    if outcome.failure in _BEFORE_MEASURING:
        fail(diags, pack, fmt, outcome.failure.value, "bench", warnings=show_warnings)
    # Errors and a count of warnings, as `build` and `render` print them: a reason for failing
    # must not scroll away behind a public pack's dozens of warnings.
    report(diags.sorted(), pack, fmt, warnings=show_warnings)
    if outcome.failure is not None:
        console.stderr().print(f"[diag.error]bench failed[/]: {outcome.failure.value}")
        sys.exit(exit_status(diags))

    out = console.stdout()
    out.print(_pass_table(result))
    floors = _floor_table(result)
    if floors is not None:
        out.print(floors)
    out.print(_tradeoff_table(result))
    if result.kind == "ablation":
        out.print(_ablation_table(result))
    out.print(f"reference: {result.reference_made}", markup=False, highlight=False)
    written = write_outputs(result, plot, images_dir, json_out, diags)
    if written is None:
        fail(diags, pack, fmt, "no output written", "bench")
    for path in written:
        out.print(f"[result.ok]wrote[/] [result.path]{path}[/]", highlight=False)
    if result.failed:
        names = ", ".join(f"`{profile_label(p)}`" for p in result.failed)
        console.stderr().print(f"[diag.error]bench incomplete[/]: {names} did not run on this driver (see above)")
        sys.exit(1)


def _pass_table(result: BenchResult) -> Table:
    order = result.by_cost()
    method = "timer queries" if result.method == "query" else "each pass finished and wall-timed"
    table = Table(title=f"GPU ms per pass, mean over {len(result.scenes)} scene{'s' * (len(result.scenes) != 1)} "
                        f"of the median of {result.frames} frame{'s' * (result.frames != 1)} "
                        f"({result.size[0]}x{result.size[1]}, {method}; {result.renderer})",
                  show_footer=True)
    table.add_column("pass", footer="frame")
    table.add_column("kind")
    for p in order:
        table.add_column(profile_label(p), justify="right", footer=f"{result.profile_ms(p):.2f}")
    for key in result.pass_order():
        cells = []
        for p in order:
            ms = result.pass_ms(p, key)
            cells.append("-" if ms is None else f"{ms:.2f}")
        table.add_row(key, result.pass_kinds.get(key, ""), *cells)
    return table


def _floor_table(result: BenchResult) -> Table | None:
    """GPU ms / floor per pass and profile: how far each pass is from a copy of the bytes it moves."""
    if not result.copy_gbps:
        return None
    order = result.by_cost()
    rows = []
    for key in result.pass_order():
        ratios = [result.floor_ratio(p, key) for p in order]
        if any(r is not None for r in ratios):
            rows.append((key, ratios))
    if not rows:
        return None
    table = Table(title=f"Passes against their floor (GPU ms / the time a {result.copy_gbps:.1f} GB/s copy takes to "
                        "move the bytes the pass reads and writes; 1× is the floor)")
    table.add_column("pass")
    table.add_column("kind")
    table.add_column("MB moved", justify="right")
    for p in order:
        table.add_column(profile_label(p), justify="right")
    for key, ratios in rows:
        moved = [c.bytes[key] for c in result.cases if key in c.bytes]
        mb = f"{max(moved) / 1e6:.1f}" if moved else "-"
        table.add_row(key, result.pass_kinds.get(key, ""), mb, *("-" if r is None else f"{r:.1f}×" for r in ratios))
    return table


def _tradeoff_table(result: BenchResult) -> Table:
    ref = profile_label(result.reference)
    ref_ms = result.profile_ms(result.reference)
    front, knee = result.front(), result.knee()
    table = Table(title=f"Speed against accuracy (reference: {ref}; FLIP = mean LDR-FLIP 0..1, "
                        f"|Δ| = per-pixel max |ΔRGB| 0..255; * on the Pareto front of ms and FLIP)")
    for name, justify in (("variant", "left"), ("frame ms", "right"), ("× ref speed", "right"), ("FLIP", "right"),
                          ("mean |Δ|", "right"), ("worst scene |Δ|", "right"), (f"px > {PIXEL_TOL}", "right"),
                          ("min PSNR dB", "right"), ("front", "left")):
        table.add_column(name, justify=justify)
    for p in result.by_cost():
        ms = result.profile_ms(p)
        mean, worst, share, psnr = result.profile_error(p)
        mark = ("* knee" if p == knee else "*") if p in front else ""
        table.add_row(profile_label(p), f"{ms:.2f}", f"{ref_ms / ms:.2f}" if ms > 0 else "-",
                      f"{result.profile_flip(p):.4f}", f"{mean:.2f}", f"{worst:.2f}", f"{share:.1%}",
                      "∞" if math.isinf(psnr) else f"{psnr:.1f}", mark)
    return table


def _ablation_table(result: BenchResult) -> Table:
    """Each effect's cost (the base's frame ms minus the frame without it) and its contribution
    (how far the frame without it lands from the base)."""
    base = result.profiles[0]
    base_ms = result.profile_ms(base)
    table = Table(title=f"Ablation on {profile_label(base)}: what each effect costs and what it contributes")
    for name in ("effect off", "frame ms", "cost ms", "cost share", "FLIP vs base", "mean |Δ| vs base"):
        table.add_column(name, justify="left" if name == "effect off" else "right")
    for p in result.profiles[1:]:
        ms = result.profile_ms(p)
        table.add_row(p.lstrip("-"), f"{ms:.2f}", f"{base_ms - ms:.2f}",
                      f"{(base_ms - ms) / base_ms:.0%}" if base_ms > 0 else "-",
                      f"{result.profile_flip(p):.4f}", f"{result.profile_error(p)[0]:.2f}")
    return table
