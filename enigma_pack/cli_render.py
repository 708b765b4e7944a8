"""`enigma-pack render`: build a pack into a temporary manifest, render one frame of a scene, write a PNG.

Every failure a user can cause (a broken pack, a missing scene, a shader the driver rejects, no GL
driver, an unwritable output) becomes a coded diagnostic and exit status 1; usage errors are
click's (exit 2). moderngl is imported only here, never by ``build`` or ``lint --no-driver``.
"""

from __future__ import annotations

import re
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import click

from .core.diagnostics import Diagnostics, Span

__all__ = ["render", "default_pack", "parse_size"]

DEFAULT_SIZE = (320, 180)
MAX_SIZE = 8192


def default_pack() -> Path:
    """``packs/EnigmaDefault`` when it exists, else the engine pack."""
    from ._paths import pack_path

    flagship = pack_path("engine").parent / "EnigmaDefault"
    return flagship if flagship.is_dir() else pack_path("engine")


def parse_size(text: str) -> tuple[int, int]:
    """Parse ``WxH`` (``320x180``; ``X`` and ``*`` also separate).

    Examples:
        >>> parse_size("64x36"), parse_size(" 320 X 180 ")
        ((64, 36), (320, 180))

    Raises:
        ValueError: Not two positive whole numbers up to 8192.
    """
    m = re.fullmatch(r"\s*(\d+)\s*[xX*]\s*(\d+)\s*", text or "")
    if not m:
        raise ValueError(f"`{text}` is not WIDTHxHEIGHT (for example 320x180)")
    w, h = int(m.group(1)), int(m.group(2))
    if not (1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE):
        raise ValueError(f"`{text}`: width and height must be between 1 and {MAX_SIZE}")
    return w, h


def _size_option(_ctx, _param, value):
    if value is None:
        return None
    try:
        return parse_size(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


def _load_scene(spec: str | None, diags: Diagnostics):
    try:
        from enigma_runtime.scene import SceneError, load_scene
    except ImportError as exc:  # pragma: no cover - the scene module ships with the runtime
        diags.emit("EP439", None, f"The runtime's scene module is missing ({exc})")
        return None
    try:
        return load_scene(spec)
    except SceneError as exc:
        diags.emit("EP439", Span(str(spec), 1, 1) if spec else None, f"Scene `{spec or 'default'}` cannot be loaded: {exc}")
    except (OSError, ValueError) as exc:
        diags.emit("EP439", Span(str(spec), 1, 1) if spec else None, f"Scene `{spec or 'default'}` cannot be loaded: {exc}")
    return None


def _with_time(scene, ticks: int | None):
    if ticks is None:
        return scene
    import dataclasses

    if dataclasses.is_dataclass(scene):
        try:
            return dataclasses.replace(scene, time_ticks=int(ticks))
        except (TypeError, ValueError):
            pass
    scene.time_ticks = int(ticks)
    return scene


def _fail(diags: Diagnostics, pack: Path, fmt: str, what: str) -> None:
    from . import console
    from .cli import report

    report(diags.sorted(), pack, fmt)
    n = len(diags.errors)
    console.stderr().print(f"[diag.error]render failed[/]: {what}" + (f" ({n} error{'s' if n != 1 else ''})" if n else ""))
    sys.exit(1)


@click.command("render")
@click.argument("pack", required=False, type=click.Path(exists=True, path_type=Path))
@click.option("--scene", "scene_spec", metavar="NAME|FILE", help="Built-in scene name or scene YAML file (default: the default scene).")
@click.option("--size", "size", metavar="WxH", callback=_size_option, help="Image size in pixels (default: the scene's, 320x180).")
@click.option("-o", "--out", "out", type=click.Path(dir_okay=False, path_type=Path), default=Path("render.png"),
              show_default=True, help="PNG file to write.")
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
@click.option("--fullscreen", "fullscreen", type=click.Choice(["auto", "fragment", "compute"]), default="auto",
              show_default=True, help="Run eligible fullscreen passes as compute dispatches (auto: on NVIDIA only).")
def render(pack: Path | None, scene_spec, size, out: Path, profile, defines, ticks, fmt, frames, timings, dump_dir,
           check_finite, debug_views, cull_camera, fullscreen) -> None:
    """Render one frame of PACK (default: EnigmaDefault, else the engine pack) to a PNG."""
    from . import console
    from .build import build_pack
    from .cli import _fmt, _selection, report

    fmt = _fmt(fmt)
    pack = pack or default_pack()
    diags = Diagnostics()
    scene = _load_scene(scene_spec, diags)
    if scene is None:
        _fail(diags, pack, fmt, "no scene")
    scene = _with_time(scene, ticks)
    if cull_camera and getattr(scene, "cull_camera", None) is None:
        diags.emit("EP447", Span(str(scene_spec), 1, 1) if scene_spec else None,
                   f"Scene `{getattr(scene, 'name', None) or 'default'}` has no `cull_camera` for "
                   "`--cull-camera`",
                   help="Add a `cull_camera:` mapping with the fields of `camera:` to the scene file")
        _fail(diags, pack, fmt, "no culling camera")
    width, height = size or tuple(getattr(scene, "size", None) or DEFAULT_SIZE)
    debug = _DebugOptions(frames, timings, dump_dir, check_finite, "regions" in debug_views, cull_camera)

    with tempfile.TemporaryDirectory(prefix="enigma-render-") as tmp:
        result = build_pack(pack, Path(tmp) / "build", _selection(profile, defines, None, None))
        report(result.diagnostics, pack, fmt)
        if not result.ok:
            n = len(result.errors)
            console.stderr().print(f"[diag.error]render failed[/]: the pack has {n} error{'s' if n != 1 else ''}")
            sys.exit(1)
        image, runtime_diags = _render_manifest(Path(tmp) / "build", scene, (width, height), pack, fmt, debug,
                                                fullscreen=fullscreen)

    report(runtime_diags.sorted(), pack, fmt)
    from enigma_runtime.capture import write_png

    try:
        write_png(image, out)
    except OSError as exc:
        diags.emit("EP443", Span(str(out), 1, 1), f"Cannot write `{out}`: {exc.strerror or exc}")
        _fail(diags, pack, fmt, "no image written")
    name = getattr(scene, "name", None) or "scene"
    console.stdout().print(f"[result.ok]rendered[/] {width}x{height} `{name}` → [result.path]{out}[/]", highlight=False)
    n = len(runtime_diags.errors)
    if n:
        # A finding of --check-finite (or a failed dump): the image is written, the run still fails.
        console.stderr().print(f"[diag.error]render failed[/]: {n} runtime error{'s' if n != 1 else ''}")
        sys.exit(1)


@dataclass(frozen=True, slots=True)
class _DebugOptions:
    frames: int = 1
    timings: bool = False
    dump_dir: Path | None = None
    check_finite: bool = False
    regions: bool = False
    cull_camera: bool = False


def _render_frames(pipeline, scene, debug: _DebugOptions):
    """Render with the debugging options: observers, timings table, region overlay."""
    from enigma_runtime.debug import FiniteChecker, TargetDumper, region_overlay, render_frames, timings_table

    from . import console

    if debug.cull_camera:
        pipeline.cull_camera = scene.cull_camera
    observers = [FiniteChecker()] if debug.check_finite else []
    last = [TargetDumper(debug.dump_dir)] if debug.dump_dir is not None else []
    image = render_frames(pipeline, scene, debug.frames, timings=debug.timings, observers=observers,
                          last_frame_observers=last)
    out = console.stdout()
    if debug.timings:
        out.print(timings_table(pipeline, pipeline.last_timings or {}, debug.frames))
    if debug.regions:
        image = region_overlay(pipeline, image)
        stats = pipeline.cull_stats()
        out.print(f"regions: {stats.visible} visible, {stats.culled} culled of {stats.total}"
                  + (" (culled by `cull_camera`)" if debug.cull_camera else ""), highlight=False)
    for dumper in last:
        if dumper.sheet is not None:
            out.print(f"[result.ok]dumped[/] {len(dumper.images)} images → [result.path]{dumper.sheet}[/]",
                      highlight=False)
    return image


def _render_manifest(root: Path, scene, size: tuple[int, int], pack: Path, fmt: str, debug: _DebugOptions | None = None,
                     fullscreen: str = "auto"):
    """Run the built manifest at ``root``; exit 1 with diagnostics on any runtime failure."""
    from enigma_runtime.context import ContextError, create_context
    from enigma_runtime.pipeline import Pipeline, PipelineError

    from .manifest.build import load

    diags = Diagnostics()
    try:
        ctx = create_context()
    except ContextError as exc:
        diags.emit("EP430", None, str(exc), help="Install `libegl1` and `libgl1-mesa-dri`")
        _fail(diags, pack, fmt, "no OpenGL")
    pipeline = None
    try:
        pipeline = Pipeline.from_manifest(load(root), root, ctx, size, diagnostics=diags, fullscreen=fullscreen)
        image = _render_frames(pipeline, scene, debug or _DebugOptions())
    except PipelineError as exc:
        for d in _error_diagnostics(exc):
            diags.emit(d.code, d.span, d.message, help=d.help, notes=d.notes)
        _fail(diags, pack, fmt, "the pipeline did not run")
    finally:
        if pipeline is not None:
            pipeline.release()
        ctx.release()
    return image, diags


def _error_diagnostics(exc) -> list:
    """Diagnostics of a runtime failure (every failing program, each through the one log path)."""
    out = []
    for one in [exc, *getattr(exc, "more", [])]:
        out.extend(one.diagnostics())
    return out
