"""What `enigma-pack bench` measures, as variants: quality profiles, a converged reference, one
option swept over its values, effects ablated one at a time — and the Pareto front of the result.

A :class:`Variant` is one build and render setting: a profile, options set on top (``-D``), a
supersampling factor and a number of frames accumulated. The bench service
(:mod:`enigma_pack.app.bench`) builds and renders each variant on every scene.

The **converged reference** (``--reference converged``) is the costliest profile with every
sample-count option (a numeric option whose name says samples, steps, taps, iterations or
resolution) at the largest value the pack allows, rendered ``supersample`` times larger in each
axis and box-filtered down in linear light, and — for packs whose image moves from frame to frame
(temporal noise) — averaged over ``accumulate`` frames: the closest the pack gets to its own
ground truth, so every profile, the costliest included, gets a true error.

:func:`pareto_front` and :func:`knee` read the speed/accuracy trade: the front is the variants no
other variant beats on both time and error; the knee is the point of the front farthest from the
straight line between its ends (both axes scaled to their range), where paying more time starts
to buy little accuracy.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["SAMPLE_OPTION", "Variant", "ablation_variants", "converged_variant", "knee", "pareto_front",
           "parse_sweep", "profile_variants", "sample_options", "sweep_variants"]

#: Option names that count samples (their largest allowed value is the converged setting).
SAMPLE_OPTION = re.compile(r"(SAMPLES|STEPS|TAPS|ITERATIONS|QUALITY|RESOLUTION|RES)(_|$)", re.IGNORECASE)


@dataclass(frozen=True, slots=True)
class Variant:
    """One setting the bench builds and renders.

    Attributes:
        label: How tables, JSON and plots name it (``HIGH``, ``SSAO_SAMPLES=4``, ``converged``).
        profile: The profile built (None: the pack's default selection).
        defines: Options set on top of the profile, ``(name, value)`` pairs.
        supersample: Rendered this many times larger in each axis, then filtered down.
        accumulate: Frames averaged into the image (1: the last frame alone).
        role: ``profile``, ``reference``, ``sweep`` or ``ablation``.
    """

    label: str
    profile: str | None = None
    defines: tuple[tuple[str, str], ...] = ()
    supersample: int = 1
    accumulate: int = 1
    role: str = "profile"

    def describe(self) -> str:
        """How the variant was made, in words (the converged reference's line in the output)."""
        parts = [f"profile {self.profile or 'default'}"]
        if self.defines:
            parts.append(", ".join(f"{k}={v}" for k, v in self.defines))
        if self.supersample > 1:
            parts.append(f"{self.supersample}x{self.supersample} supersampled, box-filtered in linear light")
        if self.accumulate > 1:
            parts.append(f"{self.accumulate} frames accumulated")
        return "; ".join(parts)


def profile_variants(profiles: list[str | None]) -> list[Variant]:
    """One variant per profile, labelled with its name (``default`` for None)."""
    return [Variant(p if p is not None else "default", p) for p in profiles]


def sample_options(options: dict) -> dict[str, str]:
    """Sample-count options of a manifest's ``options`` record -> their largest allowed value."""
    out: dict[str, str] = {}
    for name, record in (options.get("strings") or {}).items():
        if not SAMPLE_OPTION.search(name):
            continue
        allowed = []
        for value in record.get("allowed") or []:
            try:
                allowed.append((float(value), value))
            except (TypeError, ValueError):
                continue
        if allowed and all(v.lstrip("-").isdigit() for _f, v in allowed):
            out[name] = max(allowed)[1]
    return out


def converged_variant(profile: str | None, options: dict, supersample: int = 2, accumulate: int = 1) -> Variant:
    """The converged reference of ``profile`` (see the module docstring); ``options`` is the
    manifest's ``options`` record of that profile's build."""
    maxima = sample_options(options)
    return Variant("converged", profile, tuple(sorted(maxima.items())), max(1, supersample), max(1, accumulate),
                   "reference")


def parse_sweep(text: str) -> tuple[str, list[str]]:
    """``OPTION=V1,V2,…`` -> (option, values).

    Raises:
        ValueError: Not of that form, or fewer than two values.
    """
    name, sep, rest = text.partition("=")
    values = [v.strip() for v in rest.split(",") if v.strip()]
    if not sep or not re.fullmatch(r"[A-Za-z_]\w*", name.strip()) or len(values) < 2:
        raise ValueError(f"`{text}` is not OPTION=V1,V2,… with at least two values")
    return name.strip(), values


def sweep_variants(base: str | None, option: str, values: list[str]) -> list[Variant]:
    """The base profile with ``option`` set to each value in turn."""
    return [Variant(f"{option}={v}", base, ((option, v),), role="sweep") for v in values]


def ablation_variants(base: str | None, effects: list[str]) -> list[Variant]:
    """The base profile as it is (labelled with its name), then with each effect turned off."""
    head = Variant(base if base is not None else "default", base, role="ablation")
    return [head] + [Variant(f"-{e}", base, ((e, "false"),), role="ablation") for e in effects]


def pareto_front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points (time, error) no other point beats or equals on both, fastest first."""
    front = []
    for i, (t, e) in enumerate(points):
        dominated = any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for j, (t2, e2) in enumerate(points) if j != i)
        if not dominated:
            front.append(i)
    return sorted(front, key=lambda i: (points[i][0], points[i][1]))

def knee(points: list[tuple[float, float]], front: list[int]) -> int | None:
    """The index (into ``points``) of the front's knee, or None for a front of fewer than three.

    Examples:
        >>> pts = [(1.0, 10.0), (2.0, 2.0), (10.0, 1.0)]
        >>> knee(pts, pareto_front(pts))
        1
    """
    if len(front) < 3:
        return None
    ts = [points[i][0] for i in front]
    es = [points[i][1] for i in front]
    t_span = (max(ts) - min(ts)) or 1.0
    e_span = (max(es) - min(es)) or 1.0
    norm = [((t - min(ts)) / t_span, (e - min(es)) / e_span) for t, e in zip(ts, es)]
    (x0, y0), (x1, y1) = norm[0], norm[-1]
    length = ((x1 - x0) ** 2 + (y1 - y0) ** 2) ** 0.5 or 1.0

    def distance(p):
        return abs((y1 - y0) * p[0] - (x1 - x0) * p[1] + x1 * y0 - y1 * x0) / length

    best = max(range(1, len(front) - 1), key=lambda k: distance(norm[k]))
    return front[best]
