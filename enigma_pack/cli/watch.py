"""`enigma-pack watch`: edits to a pack turn into incremental rebuilds (:mod:`enigma_pack.app.watch`),
one line per rebuild, and a re-rendered preview PNG."""

from __future__ import annotations

import io
from pathlib import Path

import click
from PIL import Image

from .. import console
from ..app.fsevents import FolderEvents
from ..app.live import LivePreview
from ..app.options import parse_size
from ..app.render import save_png
from ..app.watch import Watcher, WatchEvent
from ..core.diagnostics import Diagnostics
from .common import (
    FORMAT_OPT,
    NO_CACHE_OPT,
    PACK_ARG,
    command,
    output_format,
    report,
    report_failure,
    selection,
    with_selection,
)

__all__ = ["watch"]


@command("watch")
@PACK_ARG
@click.option("-o", "--out", "out", type=click.Path(path_type=Path), default=None, help="Keep OUT built (atomically) on every change.")
@click.option("--render", "render_to", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Re-render this PNG preview after every successful rebuild.")
@click.option("--size", "size", metavar="WxH", default="320x180", show_default=True, help="Preview size.")
@click.option("--interval", type=click.FloatRange(min=0.05), default=0.5, show_default=True,
              help="Seconds between polls where the OS gives no file events (Linux's inotify wakes the watch on an edit).")
@click.option("--once", is_flag=True, help="Build once and exit (what a first iteration does).")
@click.option("--serve", is_flag=True, help="Show the latest preview and diagnostics on a page at http://127.0.0.1:PORT/ "
                                           "that refreshes on every rebuild (loopback only).")
@click.option("--port", type=click.IntRange(0, 65535), default=8000, show_default=True,
              help="Port of --serve (0: any free port).")
@click.option("--compile/--no-compile", "compile_", default=True, show_default=True,
              help="Compile the programs a change invalidates through the GL driver, so GLSL errors show "
                   "without --render (skipped where there is no OpenGL).")
@click.option("--timeout", "timeout", type=click.FloatRange(min=0), default=30, show_default=True, metavar="SECONDS",
              help="Stop a preview whose compile or any one pass takes longer than this (EP448) and keep watching; "
                   "the preview renders in a child process. 0: no limit, rendered in-process.")
@with_selection
@FORMAT_OPT
@NO_CACHE_OPT
def watch(pack: Path, out, render_to, size, interval, once, serve, port, compile_, timeout, profile, defines,
          sub_bundle, dimension, fmt) -> None:
    try:
        size_wh = parse_size(size)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--size") from None
    # Its own outputs are not edits, even inside the pack (`cd MyPack && enigma-pack watch . --render p.png`).
    w = Watcher(pack, out, selection(profile, defines, sub_bundle, dimension),
                ignore=[p for p in (render_to,) if p is not None], timeout=timeout)
    outc = console.stdout()
    fmt = output_format(fmt)

    live = LivePreview(str(pack)) if serve else None
    preview_failed = [False]

    def show(ev: WatchEvent) -> None:
        if ev.ok and compile_ and render_to is None and live is None:
            # The render compiles every program anyway; without it, compile what the edit touched.
            found = w.compile(ev.invalidated)
            ev.diagnostics = sorted([*ev.diagnostics, *found], key=lambda d: d.sort_key())
            ev.ok = not any(d.severity.value == "error" for d in found)
        report(ev.diagnostics, pack, fmt)
        errors = sum(1 for d in ev.diagnostics if d.severity.value == "error")
        what = "rebuilt" if ev.ok else f"[diag.error]failed[/] ({errors} error{'s' * (errors != 1)})"
        changed = (", ".join(ev.changed[:4]) + (" …" if len(ev.changed) > 4 else "")) if ev.changed else "initial build"
        line = (f"{what} in {ev.seconds:.2f}s — {changed}: {len(ev.invalidated)} programs invalidated, "
                f"{ev.reflattened} stages re-flattened")
        if not ev.ok and render_to is not None and render_to.is_file():
            line += f"; preview kept: {render_to} shows the last good build"
        outc.print(line, highlight=False)
        png = None
        if ev.ok and (render_to is not None or live is not None):
            png = _preview(w, render_to, size_wh, pack, fmt, ev, encode=live is not None)
            preview_failed[0] = png is None
        if live is not None:
            plain = line.replace("[diag.error]", "").replace("[/]", "")
            if ev.ok and png is None:
                errors = sum(1 for d in ev.diagnostics if d.severity.value == "error")
                plain = f"built, but the preview failed ({errors} error{'s' * (errors != 1)}); last good preview kept — {plain}"
            live.update(ev.ok and png is not None, plain, [d.concise() for d in ev.diagnostics], png)

    if live is not None:
        try:
            url = live.start(port)
        except OSError as exc:
            raise click.BadParameter(f"cannot serve on 127.0.0.1:{port}: {exc.strerror or exc}",
                                     param_hint="--port") from None
        outc.print(f"serving the preview at {url}", highlight=False)
    first = w.start()
    show(first)
    if once:
        w.close()
        # A one-shot watch is a check: a failed build, compile or preview is exit 1.
        if not first.ok or preview_failed[0]:
            raise SystemExit(1)
        return
    outc.print(f"watching {pack} (Ctrl-C to stop)", highlight=False)
    # Woken by inotify on an edit (a timer where there is none): the stat snapshot then says what changed.
    events = FolderEvents(w.root())
    try:
        while True:
            events.wait(interval if not events.available else max(interval, 5.0))
            ev = w.poll()
            if ev is not None:
                show(ev)
    except KeyboardInterrupt:
        outc.print("stopped", highlight=False)
    finally:
        events.close()
        w.close()
        if live is not None:
            live.stop()


def _preview(w: Watcher, render_to: Path | None, size: tuple[int, int], pack: Path, fmt: str, ev: WatchEvent,
             encode: bool = False):
    """Render the preview (to ``render_to`` when given); its PNG bytes when ``encode`` (the live
    page), ``b""`` otherwise, or None when it failed — a failure is reported (its diagnostics join
    the event's) and the watch goes on."""
    result = w.preview(size)
    if result.failure is not None:
        report_failure(result.diagnostics, pack, fmt, result.failure.value)
        ev.diagnostics = [*ev.diagnostics, *result.diagnostics.sorted()]
        if render_to is not None and render_to.is_file():
            console.stdout().print(f"preview kept: {render_to} shows the last build that rendered", highlight=False)
        return None
    png = b""
    if encode:
        buf = io.BytesIO()
        Image.fromarray(result.image).save(buf, format="PNG")
        png = buf.getvalue()
    if render_to is not None:
        diags = Diagnostics()
        if not save_png(result.image, render_to, diags):
            report_failure(diags, pack, fmt, "no image written")
        else:
            console.stdout().print(f"preview → {render_to}", highlight=False)
    return png
