"""What a frame spent its work on: passes run and skipped, draws, terrain regions drawn and culled,
targets allocated and their bytes, and how much of the shadow map the scene covered.

The runtime models only what a scene needs: targets are created on first use, a geometry pass
with nothing to draw (no such geometry in the scene, or none of it in view) is skipped, regions
outside the view are culled, clears of sides nobody reads are skipped
(:mod:`enigma_runtime.clears`). :class:`FrameCounters` is filled while a frame runs
(``Pipeline.counters``); :func:`frame_counters` adds the allocation totals and, on request, the
shadow-map coverage (a read-back of the shadow depth, so only when asked). ``render --timings``
prints them and ``bench --json`` stores them per case.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


__all__ = ["FrameCounters", "frame_counters"]


@dataclass(slots=True)
class FrameCounters:
    """Counts of one frame.

    Attributes:
        passes_run: Pass ids that did their work, in order.
        passes_skipped: Pass id -> why it did nothing (``nothing in view``, ``no water in the scene``).
        draws: Draw calls issued by geometry passes.
        regions_drawn: Terrain regions drawn, summed over the geometry passes.
        regions_culled: Terrain regions outside the pass's view, summed likewise.
        clears_skipped: Target sides whose clear was skipped.
    """

    passes_run: list[str] = field(default_factory=list)
    passes_skipped: dict[str, str] = field(default_factory=dict)
    draws: int = 0
    regions_drawn: int = 0
    regions_culled: int = 0
    clears_skipped: int = 0


def frame_counters(pipe, shadow_coverage: bool = False) -> dict:
    """The last frame's counters as plain data (``bench --json``), with the targets allocated so far
    and, when ``shadow_coverage``, the share of ``shadowtex0`` texels the shadow passes wrote."""
    c = pipe.counters
    targets = {}
    for (name, side), _tex in pipe.targets.allocated_sides():
        spec = pipe.targets.specs[name]
        label = f"{name}.{side}" if spec.kind in ("colortex", "shadowcolor") and spec.alt else name
        targets[label] = spec.size[0] * spec.size[1] * spec.layout.texel_bytes
    out = {
        "passes_run": len(c.passes_run),
        "passes_skipped": dict(c.passes_skipped),
        "draws": c.draws,
        "regions_drawn": c.regions_drawn,
        "regions_culled": c.regions_culled,
        "clears_skipped": c.clears_skipped,
        "targets_allocated": len(targets),
        "target_bytes": sum(targets.values()),
        "targets": targets,
    }
    if shadow_coverage:
        out["shadow_texels_covered"] = shadow_texels_covered(pipe)
    return out


def shadow_texels_covered(pipe) -> float | None:
    """Share (0..1) of ``shadowtex0`` texels nearer than the far plane after the last frame, or
    None when the pack has no shadow map (or it was never drawn)."""
    if not pipe.targets.has("shadowtex0") or ("shadowtex0", "main") not in dict(pipe.targets.allocated_sides()):
        return None
    depth = pipe.read_target("shadowtex0")
    return float(np.mean(depth < 1.0))
