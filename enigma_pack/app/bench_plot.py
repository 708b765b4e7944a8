"""Bench results turned into pictures: the speed/accuracy trade-off plot (with the Pareto front and
its knee), the curve of one swept option, and the contact sheet of every render.

Each function takes a :class:`enigma_pack.app.bench.BenchResult` and writes a PNG with Pillow; the
error axis is the mean LDR-FLIP error against the run's reference (0..1,
:mod:`enigma_pack.app.flip`), the time axis the frame's GPU milliseconds (the sum of its passes).
"""

from __future__ import annotations

import math
from pathlib import Path

from enigma_runtime.debug import contact_sheet as runtime_contact_sheet
from PIL import Image, ImageDraw, ImageFont

__all__ = ["contact_sheet", "sweep_plot", "tradeoff_plot"]


def _label(profile) -> str:
    return profile if profile is not None else "default"

_PALETTE = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75),
            (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207), (0, 0, 128), (128, 128, 0)]


def tradeoff_plot(result, path: Path, size: tuple[int, int] = (720, 440)) -> Path:
    """Draw frame time (x) against mean FLIP vs the reference (y): one faint line per scene through
    the variants in cost order, the mean over scenes as labelled points, the Pareto front in red
    and its knee circled. Written as a PNG."""
    w, h = size
    left, right, top, bottom = 70, 30, 40, 60
    img = Image.new("RGB", size, (255, 255, 255))
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    order = result.by_cost()
    max_ms = max(result.profile_ms(p) for p in order) or 1.0
    max_ms = max([max_ms] + [c.frame_ms for c in result.cases if c.profile in order])
    max_err = max([0.05] + [c.error.flip for c in result.cases if c.error is not None and c.profile in order])

    def xy(ms: float, err: float) -> tuple[float, float]:
        return (left + (w - left - right) * ms / (max_ms * 1.08),
                h - bottom - (h - top - bottom) * err / (max_err * 1.12))

    # Axes with ticks at round numbers.
    draw.line([(left, top), (left, h - bottom), (w - right, h - bottom)], fill=(0, 0, 0), width=1)
    for value in _ticks(max_ms * 1.08):
        x, _ = xy(value, 0)
        draw.line([(x, h - bottom), (x, h - bottom + 4)], fill=(0, 0, 0))
        draw.text((x - 10, h - bottom + 7), f"{value:g}", fill=(0, 0, 0), font=font)
    for value in _ticks(max_err * 1.12):
        _, y = xy(0, value)
        draw.line([(left - 4, y), (left, y)], fill=(0, 0, 0))
        draw.line([(left + 1, y), (w - right, y)], fill=(235, 235, 235))
        draw.text((left - 40, y - 6), f"{value:g}", fill=(0, 0, 0), font=font)
    draw.text((left + (w - left - right) // 2 - 90, h - 25), f"frame ms ({result.method}, {result.size[0]}x{result.size[1]})",
              fill=(0, 0, 0), font=font)
    draw.text((8, top - 28), f"mean FLIP vs {_label(result.reference)} (0..1)", fill=(0, 0, 0), font=font)
    draw.text((w - right - 300, top - 28), f"{Path(result.pack).name} on {result.renderer[:34]}", fill=(90, 90, 90), font=font)
    # One line per scene.
    for i, scene in enumerate(result.scenes):
        colour = _PALETTE[i % len(_PALETTE)]
        faint = tuple(int(c + (255 - c) * 0.55) for c in colour)
        pts = [xy(result.case(p, scene).frame_ms, result.case(p, scene).error.flip) for p in order]
        if len(pts) > 1:
            draw.line(pts, fill=faint, width=1)
        for x, y in pts:
            draw.ellipse([x - 2, y - 2, x + 2, y + 2], fill=faint)
    # The mean over scenes, labelled.
    means = {p: xy(result.profile_ms(p), result.profile_flip(p)) for p in order}
    front, knee = result.front(), result.knee()
    if len(front) > 1:
        # The Pareto front: what no other variant beats on both time and error.
        draw.line([means[p] for p in front], fill=(200, 40, 40), width=3)
    for p in order:
        x, y = means[p]
        on_front = p in front
        fill = (200, 40, 40) if on_front else (0, 0, 0)
        draw.ellipse([x - 4, y - 4, x + 4, y + 4], fill=fill)
        draw.text((x + 6, y - 14), _label(p), fill=fill, font=font)
    if knee is not None:
        x, y = means[knee]
        draw.ellipse([x - 9, y - 9, x + 9, y + 9], outline=(200, 40, 40), width=2)
        draw.text((x + 6, y + 4), "knee", fill=(200, 40, 40), font=font)
    draw.text((left + 8, h - bottom - 16), "red: Pareto front (time, FLIP)", fill=(200, 40, 40), font=font)
    # Legend of scenes.
    for i, scene in enumerate(result.scenes[: len(_PALETTE)]):
        colour = _PALETTE[i % len(_PALETTE)]
        y = top + 4 + 12 * i
        draw.line([(w - right - 190, y + 5), (w - right - 175, y + 5)], fill=colour, width=2)
        draw.text((w - right - 170, y), scene[:28], fill=(60, 60, 60), font=font)
    path.parent.mkdir(parents=True, exist_ok=True)
    img.save(path)
    return path


def _range_ticks(lo: float, hi: float) -> list[float]:
    """About five round tick values between ``lo`` and ``hi``."""
    step_list = _ticks(hi - lo)
    step = step_list[1] if len(step_list) > 1 else (hi - lo) or 1.0
    first = math.ceil(lo / step) * step
    return [round(first + i * step, 10) for i in range(int((hi - first) / step) + 1)]


def _ticks(span: float) -> list[float]:
    """About five round tick values from 0 to ``span``."""
    if span <= 0:
        return [0.0]
    raw = span / 5
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 5, 10) if m * mag >= raw)
    return [round(i * step, 10) for i in range(int(span / step) + 1)]




def contact_sheet(result, path: Path) -> Path:
    """Every case's image in a grid (the runtime's contact sheet): profiles (cheapest first) as rows,
    scenes as columns, each labelled with its profile, frame ms, mean error and scene."""
    w, _ = result.size
    chars = max(4, w // 6)
    images = []
    for profile in result.by_cost():
        head = f"{_label(profile)} {result.profile_ms(profile):.1f} ms F {result.profile_flip(profile):.3f}"
        for scene in result.scenes:
            images.append((f"{head[:chars]}\n{scene[:chars]}", result.case(profile, scene).image[..., :3]))
    sheet = runtime_contact_sheet(images, columns=len(result.scenes), cell=tuple(result.size))
    path.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(path)
    return path


def sweep_plot(result, path: Path, size: tuple[int, int] = (720, 440)) -> Path:
    """One swept option: the ms of the pass it drives (:meth:`BenchResult.sweep_pass`; the frame
    totals in the title) in the top panel, mean FLIP vs the reference in the bottom panel, against
    the option's values in the order given. Written as a PNG."""
    w, h = size
    img = Image.new("RGB", size, (255, 255, 255))
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    labels = list(result.profiles)
    values = [lab.split("=", 1)[-1] for lab in labels]
    option = labels[0].split("=", 1)[0] if labels and "=" in labels[0] else "value"
    left, right, top, mid, bottom = 70, 30, 40, h // 2, 50
    xs = [left + (w - left - right) * (i + 0.5) / max(1, len(labels)) for i in range(len(labels))]
    driven = result.sweep_pass()
    if driven is not None:
        title = f"ms of `{driven}`, the pass {option} drives (frame: {', '.join(f'{result.profile_ms(p):.0f}' for p in labels)} ms)"
        timing = [result.pass_ms(p, driven) or 0.0 for p in labels]
    else:
        title, timing = "frame ms", [result.profile_ms(p) for p in labels]
    panels = ((title, timing, top, mid - 20, (31, 119, 180)),
              (f"mean FLIP vs {_label(result.reference)}", [result.profile_flip(p) for p in labels], mid + 20,
               h - bottom, (200, 40, 40)))
    for title, ys, y0, y1, colour in panels:
        # Each panel spans its own values (a flat error curve would hide its steps against zero).
        lo, hi = min(ys), max(ys)
        pad = (hi - lo) * 0.15 or abs(hi) * 0.05 or 1e-6
        lo, hi = max(0.0, lo - pad), hi + pad
        draw.line([(left, y0), (left, y1), (w - right, y1)], fill=(0, 0, 0))
        for tick in _range_ticks(lo, hi):
            y = y1 - (y1 - y0) * (tick - lo) / (hi - lo)
            draw.line([(left - 4, y), (left, y)], fill=(0, 0, 0))
            draw.line([(left + 1, y), (w - right, y)], fill=(235, 235, 235))
            draw.text((left - 50, y - 6), f"{tick:g}", fill=(0, 0, 0), font=font)
        pts = [(x, y1 - (y1 - y0) * (v - lo) / (hi - lo)) for x, v in zip(xs, ys)]
        if len(pts) > 1:
            draw.line(pts, fill=colour, width=2)
        for (x, y), v in zip(pts, ys):
            draw.ellipse([x - 4, y - 4, x + 4, y + 4], fill=colour)
            draw.text((x + 6, y - 14), f"{v:.3g}", fill=colour, font=font)
        draw.text((left + 4, y0 - 16), title, fill=colour, font=font)
    for x, v in zip(xs, values):
        draw.text((x - 3 * len(v), h - bottom + 8), v, fill=(0, 0, 0), font=font)
    draw.text((left + (w - left - right) // 2 - 60, h - 22), f"{option} ({result.size[0]}x{result.size[1]})",
              fill=(0, 0, 0), font=font)
    draw.text((w - right - 300, 8), f"{Path(result.pack).name} on {result.renderer[:34]}", fill=(90, 90, 90), font=font)
    path.parent.mkdir(parents=True, exist_ok=True)
    img.save(path)
    return path
