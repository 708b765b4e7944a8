"""Turn passes into per-pass GPU times: timer queries or synchronised wall time, medians over frames.

:class:`PassTimer` wraps each pass in a GL timer query (``Pipeline.render(..., timings=True)``), or on
a CPU rasteriser finishes the GL work before and after each pass and takes the wall time between
(:func:`timing_method_for`); :func:`render_frames` renders a warm-up frame and N measured ones and
keeps the per-pass median (``--timings --frames N``); :func:`timings_table` prints them.
"""

from __future__ import annotations

import statistics
import time
from contextlib import contextmanager
from typing import Iterable, Iterator

import moderngl
import numpy as np

__all__ = ["PassTimer", "pass_key", "render_frames", "timing_method_for", "timings_table"]

# llvmpipe answers the first time query of a context with UINT32_MAX (the result is read as a
# 32-bit value): anything that large is "no result", not four seconds.
_INVALID_NS = 0xFFFFFFFF


# Renderer strings of CPU rasterisers: their GL work is deferred and binned, so a timer query around
# a pass's commands does not bracket the work they cause (it lands in a later pass, or at the finish).
_CPU_RENDERERS = ("llvmpipe", "softpipe", "swrast", "lavapipe", "swiftshader")


def timing_method_for(ctx) -> str:
    """``"sync"`` on a CPU rasteriser (finish every pass, take wall time), ``"query"`` on a GPU."""
    renderer = str(getattr(ctx, "info", {}).get("GL_RENDERER", "")).lower()
    return "sync" if any(name in renderer for name in _CPU_RENDERERS) else "query"


class PassTimer:
    """Per-pass GPU time, measured one of two ways.

    ``query``: one GL timer query per pass (``ctx.query(time=True)``), reused every frame; the
    GPU's own clock, with no stall between passes. ``sync``: ``glFinish`` before and after each
    pass and the wall time between; on a CPU rasteriser that is exactly the device's time for the
    pass, while a timer query would measure only the command submission.

    Attributes:
        available: False once the driver refused a timer query (then nothing is measured).
        method: ``"query"`` or ``"sync"``.
    """

    def __init__(self, ctx, method: str = "query") -> None:
        if method not in ("query", "sync"):
            raise ValueError(f"unknown timing method {method!r}")
        self.ctx = ctx
        self.method = method
        self.available = True
        self._queries: dict[int, object] = {}
        self._wall: dict[int, float] = {}
        self._ran: list[int] = []

    def start_frame(self) -> None:
        """Forget which passes ran in the previous frame."""
        self._ran = []
        self._wall = {}

    @contextmanager
    def measure(self, index: int) -> Iterator[None]:
        """Time the GL work issued inside the block for pass ``index``."""
        if self.method == "sync":
            self.ctx.finish()
            start = time.perf_counter()
            yield
            self.ctx.finish()
            self._wall[index] = (time.perf_counter() - start) * 1e3
            self._ran.append(index)
            return
        query = self._queries.get(index)
        if query is None and self.available:
            try:
                query = self._queries[index] = self.ctx.query(time=True)
            except (moderngl.Error, AttributeError):
                self.available = False
        if query is None:
            yield
            return
        with query:
            yield
        self._ran.append(index)

    def collect(self, passes: list[dict]) -> dict[str, float]:
        """Milliseconds per pass id of the passes timed since :meth:`start_frame` (waits for the GPU)."""
        out: dict[str, float] = {}
        for index in self._ran:
            if self.method == "sync":
                out[pass_key(passes, index)] = self._wall[index]
                continue
            ns = int(self._queries[index].elapsed)
            if ns < 0 or ns >= _INVALID_NS:
                continue
            out[pass_key(passes, index)] = ns / 1e6
        return out

    def release(self) -> None:
        for query in self._queries.values():
            release = getattr(query, "release", None)
            if release is not None:
                release()
        self._queries.clear()


def pass_key(passes: list[dict], index: int) -> str:
    """The key pass ``index``'s time is stored under: its id, with ``#index`` when the id repeats."""
    pid = str(passes[index].get("id", f"pass{index}"))
    if sum(1 for p in passes if str(p.get("id")) == pid) > 1:
        return f"{pid}#{index}"
    return pid


def render_frames(pipeline, scene, frames: int = 1, *, timings: bool = False, observers: Iterable = (),
                  last_frame_observers: Iterable = (), **render_kwargs) -> np.ndarray:
    """Render ``frames`` frames of ``scene`` and return the last image.

    With ``timings``, one warm-up frame runs first (shader compilation, first-use allocations and
    the driver's first query would dominate it) and ``pipeline.last_timings`` ends up as the
    per-pass median of the ``frames`` measured frames.

    Args:
        pipeline: An ``enigma_runtime.pipeline.Pipeline``.
        scene: The scene.
        frames: Frames to render (at least 1), not counting the warm-up.
        timings: Measure per-pass GPU time.
        observers: Attached to every frame (e.g. a :class:`FiniteChecker`).
        last_frame_observers: Attached to the last frame only (e.g. a :class:`TargetDumper`).
        **render_kwargs: Passed to ``pipeline.render`` (``meshes``, ``atlas``).
    """
    frames = max(1, int(frames))
    observers = list(observers)
    last = list(last_frame_observers)
    saved = list(pipeline.observers)
    samples: dict[str, list[float]] = {}
    image = None
    try:
        pipeline.observers = saved + observers
        if timings:
            pipeline.render(scene, timings=True, read="none", **render_kwargs)
        for i in range(frames):
            if i == frames - 1:
                pipeline.observers = saved + observers + last
            # Only the last frame's image is read back.
            image = pipeline.render(scene, timings=timings, read="sync" if i == frames - 1 else "none",
                                    **render_kwargs)
            for key, ms in (pipeline.last_timings or {}).items() if timings else ():
                samples.setdefault(key, []).append(ms)
    finally:
        pipeline.observers = saved
    if timings:
        order = {pass_key(pipeline.passes, i): i for i in range(len(pipeline.passes))}
        keys = sorted(samples, key=lambda k: order.get(k, 0))
        pipeline.last_timings = {k: statistics.median(samples[k]) for k in keys}
    return image


def timings_table(pipeline, timings: dict[str, float], frames: int | None = None):
    """A rich table of per-pass times: pass, kind, ms, share of the total."""
    from rich.table import Table  # reason: rich is only needed when a table is printed

    kinds = {pass_key(pipeline.passes, i): str(p.get("kind", "")) for i, p in enumerate(pipeline.passes)}
    total = sum(timings.values())
    title = "GPU time per pass"
    if frames:
        title += f" (median of {frames} frame{'s' if frames != 1 else ''})"
    timer = getattr(pipeline, "_timer", None)
    if timer is not None and timer.method == "sync":
        title += ", each pass finished and wall-timed (CPU rasteriser)"
    table = Table(title=title, show_footer=True)
    table.add_column("pass", footer="total")
    table.add_column("kind")
    table.add_column("ms", justify="right", footer=f"{total:.3f}")
    table.add_column("share", justify="right", footer="100.0%" if total > 0 else "-")
    for key, ms in timings.items():
        share = f"{100.0 * ms / total:.1f}%" if total > 0 else "-"
        table.add_row(key, kinds.get(key, ""), f"{ms:.3f}", share)
    return table
