"""`enigma-pack render`: a pack and a scene turn into a PNG (through :mod:`enigma_pack.app.render`), the
debugging output asked for, and an exit status.

Every failure a user can cause (a broken pack, a missing scene, a shader the driver rejects, no GL
driver, an unwritable output) becomes a coded diagnostic and exit status 1; usage errors are
click's (exit 2). moderngl loads only when the frame is rendered.
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path

import click

from .. import console
from ..app.options import default_pack
from ..app.render import DebugOptions, RenderFailure, RenderResult, render_pack, save_png
from ..core.diagnostics import Diagnostics
from .common import (
    NO_CACHE_OPT,
    WARNINGS_OPT,
    command,
    exit_status,
    fail,
    output_format,
    progress_bar,
    report,
    selection,
    size_option,
)

__all__ = ["input_lines", "render", "show_debug"]


def input_lines(programs) -> list[str]:
    """``render --inputs`` as text: per program a header, then one aligned row per unmodelled input."""
    lines: list[str] = ["inputs the preview does not model:"] if programs else []
    for entry in programs:
        passes = "" if list(entry.passes) == [entry.program] else f" (passes: {', '.join(entry.passes)})"
        lines.append(f"{entry.program}{passes}")
        rows = [(u.kind.value, u.type, u.name, f"{u.supply.value}: {u.value}" if u.value else u.supply.value)
                for u in entry.inputs]
        widths = [max(len(r[i]) for r in rows) for i in range(3)]
        lines.extend("  " + "  ".join(c.ljust(w) for c, w in zip(r[:3], widths)) + "  " + r[3] for r in rows)
    return lines


def counter_lines(counters: dict | None) -> list[str]:
    """What the frame ran and allocated, in a few lines (``render --timings``)."""
    if not counters:
        return []
    lines = [(f"passes: {counters['passes_run']} run, {len(counters['passes_skipped'])} skipped; "
              f"{counters['draws']} draws; terrain regions: {counters['regions_drawn']} drawn, "
              f"{counters['regions_culled']} culled; clears skipped: {counters['clears_skipped']}"),
             f"targets: {counters['targets_allocated']} allocated, {counters['target_bytes'] / 2**20:.1f} MiB"]
    coverage = counters.get("shadow_texels_covered")
    if coverage is not None:
        lines[-1] += f"; shadow map texels covered: {100 * coverage:.1f}%"
    lines.extend(f"  skipped {pid}: {why}" for pid, why in counters["passes_skipped"].items())
    return lines


def show_debug(result: RenderResult, debug: DebugOptions) -> None:
    """Print what the debugging options found: the timings table, culling statistics, dumps, inputs."""
    out = console.stdout()
    if result.timings is not None:
        out.print(result.timings)
    for line in counter_lines(result.counters):
        out.print(line, markup=False, highlight=False)
    if result.cull_stats is not None:
        stats = result.cull_stats
        out.print(f"regions: {stats.visible} visible, {stats.culled} culled of {stats.total}"
                  + (" (culled by `cull_camera`)" if debug.cull_camera else ""), highlight=False)
    for count, sheet in result.dumps:
        out.print(f"[result.ok]dumped[/] {count} images → [result.path]{sheet}[/]", highlight=False)
    for line in input_lines(result.inputs or []):
        out.print(line, markup=False, highlight=False)


def _warmup_option(value: str) -> int | None:
    if value == "auto":
        return None
    try:
        frames = int(value)
    except ValueError:
        raise click.BadParameter(f"`{value}` is not `auto` or a frame count") from None
    if not 0 <= frames <= 1000:
        raise click.BadParameter("give 0 to 1000 frames, or `auto`")
    return frames


@command("render")
@click.argument("pack", required=False, type=click.Path(exists=True, path_type=Path))
@click.option("--scene", "scene_spec", metavar="NAME|FILE", help="Built-in scene name or scene YAML file (default: the default scene).")
@click.option("--size", "size", metavar="WxH", callback=size_option, help="Image size in pixels (default: the scene's, 320x180).")
@click.option("-o", "--out", "out", type=click.Path(dir_okay=False, path_type=Path), default=Path("render.png"),
              show_default=True, help="PNG file to write.")
@click.option("--parents", is_flag=True, help="Create the folder of -o if it does not exist.")
@click.option("--profile", "profile", metavar="NAME", help="Quality profile (`profile.NAME` in shaders.properties).")
@click.option("-D", "defines", multiple=True, metavar="NAME=VALUE", help="Set an option (repeatable).")
@click.option("--time", "ticks", type=click.IntRange(min=0), metavar="TICKS", help="Time of day in ticks (0 = sunrise, 6000 = noon).")
@click.option(
    "--format", "fmt", type=click.Choice(["full", "concise", "json", "github"]), default=None,
    help="Diagnostic format (default: full on a terminal, concise otherwise).",
)
@click.option("--frames", "frames", type=click.IntRange(1, 1000), default=1, show_default=True, metavar="N",
              help="Frames to render; the image is the last one (with --timings: the frames measured).")
@click.option("--timings", is_flag=True,
              help="Print GPU time per pass (timer queries; a warm-up frame, then the median of --frames).")
@click.option("--dump-targets", "dump_dir", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Write every target after every pass of the last frame as PNGs, and DIR/contact_sheet.png.")
@click.option("--check-finite", is_flag=True,
              help="Stop at the first pass and float target holding NaN or Inf, and report it.")
@click.option("--debug", "debug_views", type=click.Choice(["regions"]), multiple=True,
              help="Debug overlay: `regions` draws terrain culling boxes (green visible, red culled).")
@click.option("--cull-camera", is_flag=True,
              help="Cull terrain with the scene's `cull_camera` instead of its camera.")
@click.option("--inputs", "inputs", is_flag=True,
              help="List, per program, the uniforms, samplers and attributes the preview does not model.")
@click.option("--fullscreen", "fullscreen", type=click.Choice(["auto", "fragment", "compute"]), default="auto",
              show_default=True, help="Run eligible fullscreen passes as compute dispatches (auto: on NVIDIA only).")
@click.option("--warmup", "warmup", default="auto", show_default=True, metavar="auto|N",
              callback=lambda _c, _p, v: _warmup_option(v),
              help="Frames rendered and discarded first; auto: until the image settles, for packs that carry "
                   "state across frames (auto-exposure, temporal filters), else none. Warm-up frames last "
                   "0.25 s of game time (what adapts over time settles), the last third 1/60 s.")
@click.option("--timeout", "timeout", type=click.FloatRange(min=0), default=0, show_default=True, metavar="SECONDS",
              help="Stop a pass (or the compile) that runs longer than this, naming it (EP448, exit 1); "
                   "the frames are then rendered in a child process. 0: no limit.")
@WARNINGS_OPT
@NO_CACHE_OPT
def render(pack: Path | None, scene_spec, size, out: Path, profile, defines, ticks, fmt, frames, timings, dump_dir,
           check_finite, debug_views, cull_camera, inputs, fullscreen, warmup, timeout, show_warnings, parents) -> None:
    fmt = output_format(fmt)
    pack = pack or default_pack()
    if not out.parent.is_dir():
        # An output in a folder that does not exist is a typo more often than a wish for new folders.
        if not parents:
            raise click.BadParameter(f"folder `{out.parent}` does not exist (--parents creates it)", param_hint="'-o'")
        out.parent.mkdir(parents=True, exist_ok=True)
    err = console.stderr()
    with progress_bar(err) as bar:
        # On a terminal, a long render (a big size, many frames) shows where it is; piped, nothing.
        task = bar.add_task("render", total=None)

        def progress(what: str, done: int, total: int) -> None:
            bar.update(task, description=what[:60], completed=done, total=total or None)

        limited = None
        if timeout:
            # reason: only a render under a limit needs the worker (it runs the frames in a child).
            from ..app.glworker import render_manifest_limited

            limited = functools.partial(render_manifest_limited, timeout=timeout)
        debug = DebugOptions(frames, timings, dump_dir, check_finite, "regions" in debug_views, cull_camera,
                             inputs, warmup, progress if err.is_terminal else None)
        result = render_pack(pack, scene_spec, size=size, selection=selection(profile, defines, None, None),
                             ticks=ticks, debug=debug, fullscreen=fullscreen, render=limited)
    if result.failure in (RenderFailure.NO_SCENE, RenderFailure.NO_CULL_CAMERA):
        fail(result.diagnostics, pack, fmt, result.failure.value)
    report(result.build_diagnostics, pack, fmt, warnings=show_warnings)
    if result.failure is RenderFailure.BUILD:
        n = sum(1 for d in result.build_diagnostics if d.severity.value == "error")
        console.stderr().print(f"[diag.error]render failed[/]: the pack has {n} error{'s' if n != 1 else ''}")
        sys.exit(exit_status(result.build_diagnostics))
    if result.failure is not None:
        fail(result.diagnostics, pack, fmt, result.failure.value)
    show_debug(result, debug)
    report(result.diagnostics.sorted(), pack, fmt, warnings=show_warnings)
    diags = Diagnostics()
    if not save_png(result.image, out, diags):
        fail(diags, pack, fmt, "no image written")
    width, height = result.size
    warmed = (f" after {result.warmup_frames} warm-up frames ({result.warmup_seconds:.1f} s of game time)"
              if result.warmup_frames else "")
    console.stdout().print(f"[result.ok]rendered[/] {width}x{height} `{result.scene.name or 'scene'}`{warmed} → "
                           f"[result.path]{out}[/]", highlight=False)
    n = len(result.diagnostics.errors)
    if n:
        # A finding of --check-finite (or a failed dump): the image is written, the run still fails.
        console.stderr().print(f"[diag.error]render failed[/]: {n} runtime error{'s' if n != 1 else ''}")
        sys.exit(1)
