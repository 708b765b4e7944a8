"""Per-pass floors: the bytes a pass must move, and the time a copy of that many bytes takes.

A fullscreen pass reads the targets it samples and writes its draw buffers; however well it is
written, it cannot beat a plain copy of the same bytes. :func:`pass_bytes` counts them per pass
from the pipeline (each sampled render target read once at level 0, each attachment written
once, 4 bytes per depth texel; clears write every side they clear; copies read and write their
texture), and :func:`copy_bandwidth` measures what a whole-texture copy achieves on this driver
in the same run. ``bench`` prints GPU ms / floor per pass, so the passes far from the hardware's
floor name themselves. Geometry and compute passes have no floor here (what they touch depends
on the scene and the program), and a pass that reads only part of a texture (a mip level, a few
taps) has a floor below the one counted: the ratio is a bound to read against, not an exact
efficiency.
"""

from __future__ import annotations

import statistics
import time

from .binding import target_for
from .context import ImageCopy
from .timing import pass_key

__all__ = ["copy_bandwidth", "pass_bytes"]



def _target_bytes(pipe, name: str) -> int | None:
    spec = pipe.targets.specs.get(name)
    if spec is None or spec.size is None:
        return None
    return spec.size[0] * spec.size[1] * spec.layout.texel_bytes


def pass_bytes(pipe) -> dict[str, int]:
    """Pass key (``enigma_runtime.timing.pass_key``) -> bytes read plus written, for the passes
    that have a floor: fullscreen passes, clears (the sides cleared in the last frame) and copies."""
    out: dict[str, int] = {}
    for index, spec in enumerate(pipe.passes):
        kind = spec.get("kind")
        key = pass_key(pipe.passes, index)
        if kind == "fullscreen":
            cp = pipe.programs.get(spec.get("program", ""))
            if cp is None:
                continue
            total = 0
            if spec.get("group") == "final":
                total += pipe.size[0] * pipe.size[1] * 4
            else:
                for a in spec.get("attachments") or []:
                    total += _target_bytes(pipe, a.get("target", "")) or 0
            read = {target_for(name, spec, cp) for name in cp.writer.samplers}
            total += sum(_target_bytes(pipe, name) or 0 for name in read if name)
            if total:
                out[key] = total
        elif kind == "clear":
            total = 0
            for (name, side), _tex in pipe.targets.allocated_sides():
                tspec = pipe.targets.specs[name]
                if tspec.clear and tspec.kind != "noisetex" and (name, side) not in pipe.clear_plan.skipped:
                    total += _target_bytes(pipe, name) or 0
            if total:
                out[key] = total
        elif kind == "copy":
            total = 0
            copy = spec.get("copy")
            if isinstance(copy, dict):
                total += 2 * (_target_bytes(pipe, copy.get("to", "")) or 0)
            for c in spec.get("copies") or []:
                total += 2 * (_target_bytes(pipe, c.get("target", "")) or 0)
            if total:
                out[key] = total
    return out


def copy_bandwidth(ctx, size: tuple[int, int], method: str, repeat: int = 10) -> float | None:
    """GB/s (bytes read plus written) of whole-texture ``glCopyImageSubData`` copies of an RGBA16F
    texture of ``size``, timed like the passes (``query``: a GL timer query around ``repeat``
    copies; ``sync``: finish, wall time); the median of three. None where copies are unavailable."""
    copier = ImageCopy()
    if not copier.available:
        return None
    w, h = size
    src = ctx.texture((w, h), 4, dtype="f2")
    dst = ctx.texture((w, h), 4, dtype="f2")
    query = ctx.query(time=True) if method == "query" else None
    try:
        copier.copy_2d(src.glo, dst.glo, w, h)
        ctx.finish()
        samples = []
        for _ in range(3):
            if query is not None:
                with query:
                    for _ in range(repeat):
                        copier.copy_2d(src.glo, dst.glo, w, h)
                seconds = query.elapsed / 1e9
            else:
                ctx.finish()
                start = time.perf_counter()
                for _ in range(repeat):
                    copier.copy_2d(src.glo, dst.glo, w, h)
                ctx.finish()
                seconds = time.perf_counter() - start
            if seconds > 0:
                samples.append(2 * w * h * 8 * repeat / seconds / 1e9)
        return statistics.median(samples) if samples else None
    finally:
        src.release()
        dst.release()
        if query is not None and hasattr(query, "release"):
            query.release()
