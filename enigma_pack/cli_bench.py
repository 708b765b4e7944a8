"""`enigma-pack bench`: every quality profile of a pack on a scene set, turned into per-pass GPU times,
a speed/accuracy table and a trade-off plot."""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import click

from .cli_render import _error_diagnostics, _fail, _load_scene, _size_option, default_pack
from .core.diagnostics import Diagnostics, Span

DEFAULT_SIZE = (320, 180)


def _pack_profiles(pack: Path, diags: Diagnostics) -> list[str | None] | None:
    """The pack's `profile.*` names (None alone when it declares none); None after build errors."""
    from .build import build_pack
    from .manifest.build import load
    from .resolve.resolver import Selection

    with tempfile.TemporaryDirectory(prefix="enigma-bench-") as tmp:
        result = build_pack(pack, Path(tmp) / "m", Selection())
        if not result.ok:
            diags.extend(result.diagnostics)
            return None
        names = list((load(Path(tmp) / "m").get("options") or {}).get("profiles") or [])
    return names or [None]


@click.command("bench")
@click.argument("pack", required=False, type=click.Path(exists=True, path_type=Path))
@click.option("--scene", "scene_specs", multiple=True, metavar="NAME|FILE",
              help="Scene to render (repeatable; default: the default scene).")
@click.option("--profile", "profiles", multiple=True, metavar="NAME",
              help="Profile to measure (repeatable; default: every `profile.*` of the pack).")
@click.option("--size", "size", metavar="WxH", callback=_size_option, help="Frame size (default 320x180).")
@click.option("--frames", type=click.IntRange(1, 100), default=3, show_default=True,
              help="Measured frames per profile and scene; pass times are their medians.")
@click.option("--warmup", type=click.IntRange(0, 100), default=1, show_default=True,
              help="Untimed frames first (with 0, drivers that compile shaders at first draw, like llvmpipe, "
                   "time the compilation too).")
@click.option("--reference", metavar="NAME", help="Profile the images are compared with (default: the costliest).")
@click.option("--method", type=click.Choice(["auto", "query", "sync"]), default="auto", show_default=True,
              help="query: GL timer queries; sync: finish each pass and take wall time; auto: sync on a CPU "
                   "rasteriser, query on a GPU.")
@click.option("--fullscreen", type=click.Choice(["auto", "fragment", "compute"]), default="auto", show_default=True,
              help="Run eligible fullscreen passes as compute dispatches (auto: on NVIDIA only).")
@click.option("-D", "defines", multiple=True, metavar="NAME=VALUE", help="Set an option on top of every profile.")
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
def bench(pack: Path | None, scene_specs, profiles, size, frames, warmup, reference, method, fullscreen, defines,
          plot, images_dir, json_out, fmt) -> None:
    """Measure every quality profile of PACK (default: EnigmaDefault): per-pass GPU ms and how far each
    profile's image is from the reference profile's (the speed/accuracy trade)."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from . import console
    from .bench import contact_sheet, profile_label, run_bench, tradeoff_plot
    from .cli import _fmt, _parse_defines, report

    fmt = _fmt(fmt)
    pack = pack or default_pack()
    diags = Diagnostics()
    scenes = []
    for spec in scene_specs or (None,):
        scene = _load_scene(spec, diags)
        if scene is None:
            _fail(diags, pack, fmt, "no scene")
        scenes.append(scene)
    names = [s.name for s in scenes]
    if len(set(names)) != len(names):
        diags.emit("EP520", None, "Two scenes share the name `" + next(n for n in names if names.count(n) > 1) + "`",
                   help="Give each scene file its own `name:`")
        _fail(diags, pack, fmt, "ambiguous scenes")
    chosen: list[str | None] = list(profiles)
    if not chosen:
        found = _pack_profiles(pack, diags)
        if found is None:
            report(diags.sorted(), pack, fmt)
            console.stderr().print("[diag.error]bench failed[/]: the pack has errors")
            sys.exit(1)
        chosen = found
    if reference is not None and reference not in chosen:
        diags.emit("EP521", None, f"Reference profile `{reference}` is not among the measured profiles",
                   help="Measure it too: add `--profile " + reference + "`")
        _fail(diags, pack, fmt, "no reference")
    size = size or DEFAULT_SIZE
    total = len(chosen) * len(scenes)

    from enigma_runtime.context import ContextError
    from enigma_runtime.pipeline import PipelineError

    err = console.stderr()
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=err, disable=not err.is_terminal, transient=True) as progress:
        task = progress.add_task("bench", total=total)

        def step(profile, scene):
            progress.update(task, advance=1, description=f"{profile_label(profile)} · {scene}")

        def failed(profile, exc):
            for d in _error_diagnostics(exc):
                diags.emit(d.code, d.span, f"Profile `{profile_label(profile)}`: {d.message}", help=d.help, notes=d.notes)

        try:
            result = run_bench(pack, chosen, scenes, size, diags, frames=frames, warmup=warmup, method=method,
                               reference=reference, defines=_parse_defines(defines), fullscreen=fullscreen,
                               on_case=step, on_error=failed)
        except ContextError as exc:
            diags.emit("EP430", None, str(exc), help="Install `libegl1` and `libgl1-mesa-dri`")
            _fail(diags, pack, fmt, "no OpenGL")
        except PipelineError as exc:
            for d in _error_diagnostics(exc):
                diags.emit(d.code, d.span, d.message, help=d.help, notes=d.notes)
            _fail(diags, pack, fmt, "the pipeline did not run")
    report(diags.sorted(), pack, fmt)
    if result is None:
        console.stderr().print("[diag.error]bench failed[/]: a profile has errors")
        sys.exit(1)
    if not result.profiles:
        console.stderr().print("[diag.error]bench failed[/]: no profile runs on this driver")
        sys.exit(1)

    out = console.stdout()
    out.print(_pass_table(result))
    out.print(_tradeoff_table(result))
    written = []
    try:
        written.append(tradeoff_plot(result, plot))
        if images_dir is not None:
            from enigma_runtime.capture import write_png

            for case in result.cases:
                write_png(case.image, images_dir / profile_label(case.profile) / f"{case.scene}.png")
            written.append(contact_sheet(result, images_dir / "sheet.png"))
        if json_out is not None:
            json_out.parent.mkdir(parents=True, exist_ok=True)
            json_out.write_text(json.dumps(result.to_json(), indent=2) + "\n")
            written.append(json_out)
    except OSError as exc:
        diags.emit("EP522", Span(str(getattr(exc, "filename", "") or plot), 1, 1),
                   f"Cannot write bench output: {exc.strerror or exc}")
        _fail(diags, pack, fmt, "no output written")
    for path in written:
        out.print(f"[result.ok]wrote[/] [result.path]{path}[/]", highlight=False)
    if result.failed:
        names = ", ".join(f"`{profile_label(p)}`" for p in result.failed)
        console.stderr().print(f"[diag.error]bench incomplete[/]: {names} did not run on this driver (see above)")
        sys.exit(1)


def _pass_table(result):
    from rich.table import Table

    from .bench import profile_label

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


def _tradeoff_table(result):
    import math

    from rich.table import Table

    from .bench import PIXEL_TOL, profile_label

    ref = profile_label(result.reference)
    ref_ms = result.profile_ms(result.reference)
    table = Table(title=f"Speed against accuracy (reference: {ref}; error = per-pixel max |ΔRGB|, 0..255)")
    for name, justify in (("profile", "left"), ("frame ms", "right"), ("× ref speed", "right"),
                          ("mean |Δ|", "right"), ("worst scene |Δ|", "right"), (f"px > {PIXEL_TOL}", "right"),
                          ("min PSNR dB", "right")):
        table.add_column(name, justify=justify)
    for p in result.by_cost():
        ms = result.profile_ms(p)
        mean, worst, share, psnr = result.profile_error(p)
        table.add_row(profile_label(p), f"{ms:.2f}", f"{ref_ms / ms:.2f}" if ms > 0 else "-", f"{mean:.2f}",
                      f"{worst:.2f}", f"{share:.1%}", "∞" if math.isinf(psnr) else f"{psnr:.1f}")
    return table
