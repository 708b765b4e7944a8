"""Turn a running pipeline into debug output: target dumps, pass timings, a NaN/Inf tracer, region overlays.

The pipeline calls *observers* after every pass and once at the end of a frame
(``Pipeline.observers``; each has ``after_pass(pipeline, index, spec)`` and ``after_frame(pipeline)``):

* :class:`TargetDumper` writes every target a pass wrote as a PNG, every allocated target at the end,
  and a labelled contact sheet of all of them (``enigma-pack render --dump-targets DIR``);
* :class:`FiniteChecker` reads back the float targets a pass wrote and reports the first pass and
  target holding NaN or Inf (EP444, ``--check-finite``).

:class:`PassTimer` wraps each pass in a GL timer query (``Pipeline.render(..., timings=True)``);
:func:`render_frames` renders a warm-up frame and N measured ones and keeps the per-pass median
(``--timings --frames N``). :func:`terrain_boxes`, :func:`cull_stats` and :func:`region_overlay` show
the terrain culling regions, green where the culling camera sees them and red where it culls them
(``--debug regions``, ``--cull-camera``).

How targets are shown (the PNGs are for eyes, not for numbers):

* normalized formats (``RGBA8``, ``RGBA16``, ...): the stored 0..1 values as 0..255, no transfer
  function; signed normalized: ``v * 0.5 + 0.5``;
* float formats (``RGBA16F``, ``R11F_G11F_B10F``, ``RGBA32F``): clamped to 0..1, then sRGB-encoded
  (IEC 61966-2-1); NaN and Inf texels are magenta;
* depth: ``depthtex`` linearised with the camera's near and far planes (``shadowtex`` is already
  linear: an orthographic projection), then the drawn texels normalised from black (nearest) to light
  grey (farthest); texels at the clear depth 1.0 are white;
* integer formats: false colour, one hue per distinct value (golden-ratio hue steps over a hash of
  the channels), zero black;
* one channel is grey, two are red and green; alpha is not shown.
"""

from __future__ import annotations

import math
import re
import statistics
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator

import numpy as np

from enigma_pack.core.diagnostics import Span

from .capture import read_rgba8, read_texture

__all__ = [
    "CONTACT_CELL",
    "CONTACT_COLUMNS",
    "CullStats",
    "DumpedImage",
    "FiniteChecker",
    "NonFinite",
    "PassTimer",
    "RegionBox",
    "TargetDumper",
    "box_visibility",
    "camera_world_to_clip",
    "contact_sheet",
    "contact_sheet_size",
    "cull_stats",
    "overlay_regions",
    "region_overlay",
    "render_frames",
    "terrain_boxes",
    "timings_table",
    "view_kind",
    "viewable",
    "written_targets",
]

# -- viewing -------------------------------------------------------------------------------------

_MAGENTA = np.array([255, 0, 255], np.uint8)
_DEPTH_FAR_GREY = 0.8  # the farthest drawn texel; white is kept for "nothing drawn"


def view_kind(layout, kind: str = "colortex") -> str:
    """How a target is shown: ``unorm``, ``snorm``, ``float``, ``integer``, ``depth`` or ``ortho_depth``.

    Args:
        layout: The target's :class:`enigma_runtime.formats.TextureLayout`.
        kind: The target kind (``colortex``, ``depthtex``, ``shadowtex``, ...).
    """
    if layout.depth:
        return "ortho_depth" if kind == "shadowtex" else "depth"
    if layout.integer:
        return "integer"
    if layout.dtype in ("f2", "f4"):
        return "float"
    if layout.dtype.startswith("ni"):
        return "snorm"
    return "unorm"


def _srgb(linear: np.ndarray) -> np.ndarray:
    return np.where(linear <= 0.0031308, linear * 12.92, 1.055 * np.power(linear, 1.0 / 2.4) - 0.055)


def _rgb(data: np.ndarray) -> np.ndarray:
    """(H, W, C) -> (H, W, 3): grey for one channel, blue 0 for two, alpha dropped."""
    c = data.shape[2]
    if c == 1:
        return np.repeat(data, 3, axis=2)
    if c == 2:
        return np.concatenate([data, np.zeros_like(data[..., :1])], axis=2)
    return data[..., :3]


def _false_colour(data: np.ndarray) -> np.ndarray:
    ints = data.astype(np.int64)
    h = np.zeros(ints.shape[:2], np.uint64)
    for i, prime in zip(range(ints.shape[2]), (73856093, 19349663, 83492791, 2654435761)):
        h ^= (ints[..., i].astype(np.uint64) * np.uint64(prime)) & np.uint64(0xFFFFFFFF)
    hue = (h.astype(np.float64) * 0.6180339887498949) % 1.0
    # HSV (hue, 0.7, 0.95) -> RGB.
    s, v = 0.7, 0.95
    k = (np.stack([hue * 6.0 + 5.0, hue * 6.0 + 3.0, hue * 6.0 + 1.0], axis=2)) % 6.0
    rgb = v - v * s * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)
    rgb[~np.any(ints != 0, axis=2)] = 0.0
    return rgb


def _depth_view(depth: np.ndarray, linearise: bool, near: float, far: float) -> np.ndarray:
    d = depth[..., 0].astype(np.float64)
    drawn = d < 1.0
    if linearise:
        n, f = max(near, 1e-6), max(far, near + 1e-6)
        z = 2.0 * d - 1.0
        dist = 2.0 * n * f / np.maximum(f + n - z * (f - n), 1e-12)
    else:
        dist = d
    out = np.ones_like(d)
    if drawn.any():
        lo, hi = float(dist[drawn].min()), float(dist[drawn].max())
        span = hi - lo
        out[drawn] = _DEPTH_FAR_GREY * ((dist[drawn] - lo) / span if span > 0 else 0.0)
    return np.repeat(out[..., None], 3, axis=2)


def viewable(data: np.ndarray, kind: str, near: float = 0.05, far: float = 256.0) -> np.ndarray:
    """An ``(H, W, 3)`` uint8 picture of target contents (:func:`view_kind` names the mapping).

    Args:
        data: ``(H, W, C)`` float32 as :func:`enigma_runtime.capture.read_texture` returns it.
        kind: The mapping, from :func:`view_kind`.
        near: Near plane of the camera that drew a ``depth`` target.
        far: Its far plane.

    Examples:
        >>> px = np.array([[[0.5, 0.0, 2.0, 1.0]]], np.float32)
        >>> viewable(px, "float")[0, 0].tolist(), viewable(px, "unorm")[0, 0].tolist()
        ([188, 0, 255], [128, 0, 255])
    """
    if kind in ("depth", "ortho_depth"):
        rgb = _depth_view(data, kind == "depth", near, far)
    elif kind == "integer":
        rgb = _false_colour(data)
    else:
        rgb = _rgb(data).astype(np.float64)
        bad = ~np.all(np.isfinite(rgb), axis=2)
        rgb = np.nan_to_num(rgb, nan=0.0, posinf=1.0, neginf=0.0)
        if kind == "snorm":
            rgb = rgb * 0.5 + 0.5
        rgb = np.clip(rgb, 0.0, 1.0)
        if kind == "float":
            rgb = _srgb(rgb)
        out = (rgb * 255.0 + 0.5).astype(np.uint8)
        out[bad] = _MAGENTA
        return out
    return (np.clip(rgb, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


# -- what a pass wrote ---------------------------------------------------------------------------

OUTPUT = "output"  # the name :func:`written_targets` gives the final pass's RGBA8 image


def written_targets(pipeline, spec: dict) -> list[tuple[str, str]]:
    """The ``(target, side)`` pairs a pass wrote in the frame being rendered, in slot order.

    Geometry passes list their colour attachments and, when they write depth, their depth target;
    the final pass lists :data:`OUTPUT`; compute passes the targets behind the images their program
    declares; copy passes their destinations; clears list nothing. A pass that drew nothing (no
    program, no mesh) lists nothing.
    """
    kind = spec.get("kind")
    targets = pipeline.targets
    cp = pipeline.programs.get(spec.get("program", ""))
    out: list[tuple[str, str]] = []

    def colour_attachments() -> None:
        for a in sorted(spec.get("attachments") or [], key=lambda a: a.get("slot", 0)):
            name = a.get("target", "")
            if targets.has(name):
                out.append((name, targets.side_of(name, a.get("side", "main"))))

    if kind == "geometry":
        scene = getattr(pipeline, "_scene_cache", None)
        gpu = scene[2] if scene else {}
        if cp is None or gpu.get(spec.get("geometry", "")) is None:
            return []
        colour_attachments()
        depth = "shadowtex0" if spec.get("group") == "shadow" else "depthtex0"
        if targets.has(depth) and (spec.get("depth") or {}).get("write"):
            out.append((depth, "main"))
    elif kind == "fullscreen":
        if cp is None:
            return []
        if spec.get("group") == "final":
            return [(OUTPUT, "main")]
        colour_attachments()
    elif kind == "compute":
        if cp is None or not cp.compute:
            return []
        for image in cp.writer.images:
            m = re.fullmatch(r"(colorimg|shadowcolorimg)(\d+)", image)
            if not m:
                continue
            name = ("colortex" if m.group(1) == "colorimg" else "shadowcolor") + str(int(m.group(2)))
            if targets.has(name):
                side = (spec.get("reads") or {}).get(name) or pipeline._latest.get(name, "main")
                out.append((name, targets.side_of(name, side)))
    elif kind == "copy":
        copy = spec.get("copy")
        if isinstance(copy, dict) and targets.has(copy.get("to", "")) and targets.has(copy.get("from", "")):
            out.append((copy["to"], "main"))
        for c in spec.get("copies") or []:
            if targets.has(c.get("target", "")):
                out.append((c["target"], targets.side_of(c["target"], c.get("to", "main"))))
    return out


def _read(pipeline, name: str, side: str) -> np.ndarray:
    if name == OUTPUT:
        return read_rgba8(pipeline._output_texture()).astype(np.float32) / 255.0
    return read_texture(pipeline.targets.texture(name, side))


def _kind_of(pipeline, name: str) -> str:
    if name == OUTPUT:
        return "unorm"
    spec = pipeline.targets.specs[name]
    return view_kind(spec.layout, spec.kind)


# -- target dumps --------------------------------------------------------------------------------

#: Thumbnail box of one contact-sheet cell, in pixels (images are scaled to fit, aspect kept).
CONTACT_CELL = (160, 90)
#: Cells per contact-sheet row (fewer when there are fewer images).
CONTACT_COLUMNS = 6
_PAD = 4
_LABEL_LINES = 2
_LINE_HEIGHT = 13


def contact_sheet_size(count: int, columns: int = CONTACT_COLUMNS,
                       cell: tuple[int, int] = CONTACT_CELL) -> tuple[int, int]:
    """Pixel size of the contact sheet of ``count`` images.

    Examples:
        >>> contact_sheet_size(8), contact_sheet_size(2)
        ((1008, 256), (336, 128))
    """
    if count <= 0:
        return (0, 0)
    cols = max(1, min(columns, count))
    rows = math.ceil(count / cols)
    cell_w = cell[0] + 2 * _PAD
    cell_h = cell[1] + 3 * _PAD + _LABEL_LINES * _LINE_HEIGHT
    return cols * cell_w, rows * cell_h


def _font():
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=11)
    except (TypeError, OSError):  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def contact_sheet(images: list[tuple[str, np.ndarray]], columns: int = CONTACT_COLUMNS,
                  cell: tuple[int, int] = CONTACT_CELL):
    """A labelled grid of ``(label, (H, W, 3) uint8)`` images as a Pillow RGB image.

    Each cell holds the image scaled to fit ``cell`` (nearest-neighbour when enlarged, so texels stay
    visible) and up to two label lines under it (``label`` split at the first newline).
    """
    from PIL import Image, ImageDraw

    width, height = contact_sheet_size(len(images), columns, cell)
    sheet = Image.new("RGB", (max(1, width), max(1, height)), (32, 32, 36))
    if not images:
        return sheet
    draw = ImageDraw.Draw(sheet)
    font = _font()
    cols = max(1, min(columns, len(images)))
    cell_w = cell[0] + 2 * _PAD
    cell_h = cell[1] + 3 * _PAD + _LABEL_LINES * _LINE_HEIGHT
    for i, (label, pixels) in enumerate(images):
        x0, y0 = (i % cols) * cell_w, (i // cols) * cell_h
        img = Image.fromarray(np.ascontiguousarray(pixels, dtype=np.uint8), "RGB")
        scale = min(cell[0] / img.width, cell[1] / img.height)
        size = (max(1, round(img.width * scale)), max(1, round(img.height * scale)))
        img = img.resize(size, Image.Resampling.NEAREST if scale >= 1.0 else Image.Resampling.BOX)
        sheet.paste(img, (x0 + _PAD + (cell[0] - size[0]) // 2, y0 + _PAD + (cell[1] - size[1]) // 2))
        frame = (x0 + _PAD - 1, y0 + _PAD - 1, x0 + _PAD + cell[0], y0 + _PAD + cell[1])
        draw.rectangle(frame, outline=(80, 80, 88))
        for line_no, line in enumerate(label.split("\n", 1)[:_LABEL_LINES]):
            at = (x0 + _PAD, y0 + 2 * _PAD + cell[1] + line_no * _LINE_HEIGHT)
            draw.text(at, line, fill=(230, 230, 230), font=font)
    return sheet


@dataclass(frozen=True, slots=True)
class DumpedImage:
    """One PNG a :class:`TargetDumper` wrote.

    Attributes:
        path: The file.
        index: Pass index (``len(passes)`` for the end-of-frame dump).
        pass_id: The pass id (``end`` for the end-of-frame dump).
        target: Target name (``output`` for the final image).
        side: ``main`` or ``alt``.
        size: ``(width, height)`` of the target.
    """

    path: Path
    index: int
    pass_id: str
    target: str
    side: str
    size: tuple[int, int]


_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]+")


class TargetDumper:
    """Observer writing ``DIR/<NN>_<pass>_<target>[_alt].png`` after each pass and a contact sheet.

    ``NN`` is the pass index (zero-padded to the width of the pass count); after the last pass every
    allocated target is written once more as ``<NN>_end_<target>[_alt].png`` with ``NN`` = the pass
    count, the final image as ``<NN>_end_output.png``, and ``DIR/contact_sheet.png`` shows them all
    in order. Files of earlier runs are not deleted. A write failure is reported once (EP445) and
    ends the dump.

    Attributes:
        directory: The output folder (created on the first write).
        images: What was written this frame, in order.
        sheet: Path of the contact sheet once written.
    """

    def __init__(self, directory) -> None:
        self.directory = Path(directory)
        self.images: list[DumpedImage] = []
        self.sheet: Path | None = None
        self._views: list[tuple[str, np.ndarray]] = []
        self._failed = False
        self._frame_done = False

    def _width(self, pipeline) -> int:
        return max(2, len(str(len(pipeline.passes))))

    def _write(self, pipeline, index: int, pass_id: str, name: str, side: str) -> None:
        from .capture import write_png

        data = _read(pipeline, name, side)
        near = far = None
        frame = getattr(pipeline, "_frame", None)
        if frame is not None:
            near, far = frame.values.get("near"), frame.values.get("far")
        view = viewable(data, _kind_of(pipeline, name), float(near or 0.05), float(far or 256.0))
        number = f"{index:0{self._width(pipeline)}d}"
        stem = f"{number}_{_UNSAFE.sub('-', pass_id)}_{name}{'_alt' if side == 'alt' else ''}"
        path = self.directory / f"{stem}.png"
        try:
            write_png(view, path)
        except OSError as exc:
            self._fail(pipeline, path, exc)
            return
        h, w = data.shape[:2]
        self.images.append(DumpedImage(path, index, pass_id, name, side, (w, h)))
        label_target = f"{name}.{side}" if name.startswith("colortex") or side == "alt" else name
        self._views.append((f"{number}  {pass_id}\n{label_target} {w}x{h}", view))

    def _fail(self, pipeline, path: Path, exc: OSError) -> None:
        self._failed = True
        pipeline.diagnostics.emit("EP445", None,
                                  f"Cannot write the target dump `{path}`: {exc.strerror or exc}",
                                  help="Pass a writable folder to `--dump-targets`")

    def after_pass(self, pipeline, index: int, spec: dict) -> None:
        """Dump every target pass ``index`` wrote."""
        if self._frame_done:
            # A new frame overwrites the files of the previous one; the lists follow.
            self.images, self._views, self.sheet, self._frame_done = [], [], None, False
        if self._failed:
            return
        for name, side in written_targets(pipeline, spec):
            if self._failed:
                return
            self._write(pipeline, index, str(spec.get("id", f"pass{index}")), name, side)

    def after_frame(self, pipeline) -> None:
        """Dump every allocated target and the final image, then write the contact sheet."""
        self._frame_done = True
        if self._failed:
            return
        end = len(pipeline.passes)
        for key in pipeline.allocated_textures():
            name, _, side = key.partition(".")
            if self._failed:
                return
            self._write(pipeline, end, "end", name, side or "main")
        if not self._failed and getattr(pipeline, "_output", None) is not None:
            self._write(pipeline, end, "end", OUTPUT, "main")
        if self._failed or not self._views:
            return
        path = self.directory / "contact_sheet.png"
        sheet = np.asarray(contact_sheet(self._views))
        from .capture import write_png

        try:
            write_png(sheet, path)
        except OSError as exc:
            self._fail(pipeline, path, exc)
            return
        self.sheet = path


# -- NaN / Inf tracer ----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class NonFinite:
    """The first non-finite output :class:`FiniteChecker` found.

    Attributes:
        pass_index: Index of the pass in the manifest.
        pass_id: Its id.
        program: Its manifest program key.
        target: The target holding the values.
        side: ``main`` or ``alt``.
        count: Pixels with at least one NaN or Inf channel.
        nan: Pixels with a NaN channel.
        inf: Pixels with an infinite channel.
        first: ``(x, y)`` of the first such pixel, top-left origin, rows first.
        value: That pixel's channels.
        frame: ``frameCounter`` of the frame.
    """

    pass_index: int
    pass_id: str
    program: str
    target: str
    side: str
    count: int
    nan: int
    inf: int
    first: tuple[int, int]
    value: tuple[float, ...]
    frame: int


def _entry_span(pipeline, program: str) -> Span | None:
    record = (pipeline.manifest.get("programs") or {}).get(program) or {}
    stages = record.get("stages") or {}
    for stage in ("fragment", "compute", "vertex"):
        entry = (stages.get(stage) or {}).get("entry")
        if entry:
            return Span(str(entry), 1, 1)
    return None


class FiniteChecker:
    """Observer that stops at the first pass and float target holding NaN or Inf, and reports it (EP444).

    Only the channels the format has are checked (a padded RGB target's alpha is not Iris's).

    Attributes:
        finding: The first :class:`NonFinite`, or None while every checked target is finite.
        checked: ``(pass id, target, side)`` of every read-back so far.
    """

    def __init__(self) -> None:
        self.finding: NonFinite | None = None
        self.checked: list[tuple[str, str, str]] = []

    def after_pass(self, pipeline, index: int, spec: dict) -> None:
        """Read back the float targets pass ``index`` wrote; record and report the first non-finite one."""
        if self.finding is not None:
            return
        from .formats import layout_for

        for name, side in written_targets(pipeline, spec):
            if name == OUTPUT:
                continue
            tspec = pipeline.targets.specs[name]
            if tspec.layout.depth or tspec.layout.dtype not in ("f2", "f4"):
                continue
            data = read_texture(pipeline.targets.texture(name, side))
            channels = min(data.shape[2], layout_for(tspec.layout.name).components)
            data = data[..., :channels]
            self.checked.append((str(spec.get("id")), name, side))
            finite = np.isfinite(data)
            bad = ~finite.all(axis=2)
            if not bad.any():
                continue
            ys, xs = np.nonzero(bad)
            first = (int(xs[0]), int(ys[0]))
            self.finding = NonFinite(
                pass_index=index,
                pass_id=str(spec.get("id", "")),
                program=str(spec.get("program", "")),
                target=name,
                side=side,
                count=int(bad.sum()),
                nan=int(np.isnan(data).any(axis=2).sum()),
                inf=int(np.isinf(data).any(axis=2).sum()),
                first=first,
                value=tuple(float(v) for v in data[first[1], first[0]]),
                frame=int(getattr(pipeline.state, "frame", 0)),
            )
            self._report(pipeline, self.finding, tspec.layout.requested or tspec.layout.name)
            return

    def after_frame(self, pipeline) -> None:
        """Nothing to do at the end of a frame."""

    def _report(self, pipeline, f: NonFinite, fmt: str) -> None:
        kinds = ", ".join(part for part in (f"{f.nan} with NaN" if f.nan else "",
                                            f"{f.inf} with Inf" if f.inf else "") if part)
        w, h = pipeline.targets.specs[f.target].size
        value = ", ".join(_number(v) for v in f.value)
        pipeline.diagnostics.emit(
            "EP444",
            _entry_span(pipeline, f.program),
            f"Pass `{f.pass_id}` wrote non-finite values into `{f.target}` ({f.side} side): "
            f"{f.count} of {w * h} pixels ({kinds}), first at ({f.first[0]}, {f.first[1]})",
            help=f"Guard the divisions and `sqrt`/`log`/`pow`/`normalize` arguments of `{f.program}`",
            notes=[
                f"pixel ({f.first[0]}, {f.first[1]}) from the top left = ({value})",
                f"`{f.target}` is `{fmt}`; frame {f.frame}; passes after `{f.pass_id}` were not checked",
            ],
        )


def _number(v: float) -> str:
    if math.isnan(v):
        return "NaN"
    if math.isinf(v):
        return "Inf" if v > 0 else "-Inf"
    return f"{v:.6g}"


# -- timings -------------------------------------------------------------------------------------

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
        import time

        import moderngl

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
                out[_pass_key(passes, index)] = self._wall[index]
                continue
            ns = int(self._queries[index].elapsed)
            if ns < 0 or ns >= _INVALID_NS:
                continue
            out[_pass_key(passes, index)] = ns / 1e6
        return out

    def release(self) -> None:
        for query in self._queries.values():
            release = getattr(query, "release", None)
            if release is not None:
                release()
        self._queries.clear()


def _pass_key(passes: list[dict], index: int) -> str:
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
            pipeline.render(scene, timings=True, **render_kwargs)
        for i in range(frames):
            if i == frames - 1:
                pipeline.observers = saved + observers + last
            image = pipeline.render(scene, timings=timings, **render_kwargs)
            for key, ms in (pipeline.last_timings or {}).items() if timings else ():
                samples.setdefault(key, []).append(ms)
    finally:
        pipeline.observers = saved
    if timings:
        order = {_pass_key(pipeline.passes, i): i for i in range(len(pipeline.passes))}
        keys = sorted(samples, key=lambda k: order.get(k, 0))
        pipeline.last_timings = {k: statistics.median(samples[k]) for k in keys}
    return image


def timings_table(pipeline, timings: dict[str, float], frames: int | None = None):
    """A rich table of per-pass times: pass, kind, ms, share of the total."""
    from rich.table import Table

    kinds = {_pass_key(pipeline.passes, i): str(p.get("kind", "")) for i, p in enumerate(pipeline.passes)}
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


# -- culling regions -----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class RegionBox:
    """The box of one terrain culling region over every terrain layer, in world coordinates.

    Attributes:
        key: Region coordinates ``(x // 64, z // 64)``.
        lo: ``(3,)`` lower corner.
        hi: ``(3,)`` upper corner.
    """

    key: tuple[int, int]
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class CullStats:
    """Terrain regions the culling camera keeps and drops.

    Attributes:
        visible: Regions whose box touches the culling frustum.
        culled: Regions wholly outside it.
    """

    visible: int
    culled: int

    @property
    def total(self) -> int:
        return self.visible + self.culled


_TERRAIN = ("terrain_solid", "terrain_cutout", "terrain_translucent")


def terrain_boxes(meshes: dict) -> list[RegionBox]:
    """One :class:`RegionBox` per terrain region key, the union of the layers' boxes, sorted by key."""
    boxes: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}
    for name in _TERRAIN:
        mesh = (meshes or {}).get(name)
        if mesh is None:
            continue
        origin = np.asarray(getattr(mesh, "origin", (0.0, 0.0, 0.0)), np.float64)
        for r in getattr(mesh, "regions", None) or []:
            if int(getattr(r, "count", 0)) <= 0:
                continue
            key = tuple(getattr(r, "key", (0, 0)))
            lo = np.asarray(r.bounds_min, np.float64) + origin
            hi = np.asarray(r.bounds_max, np.float64) + origin
            if key in boxes:
                lo, hi = np.minimum(lo, boxes[key][0]), np.maximum(hi, boxes[key][1])
            boxes[key] = (lo, hi)
    return [RegionBox(k, tuple(map(float, lo)), tuple(map(float, hi)))  # type: ignore[arg-type]
            for k, (lo, hi) in sorted(boxes.items())]


def camera_world_to_clip(camera, aspect: float) -> np.ndarray:
    """World -> clip matrix (float64) of a scene camera."""
    proj = np.asarray(camera.projection_matrix(aspect), np.float64)
    return proj @ np.asarray(camera.world_view_matrix(), np.float64)


def box_visibility(boxes: list[RegionBox], world_to_clip: np.ndarray) -> np.ndarray:
    """Per box, whether it touches the frustum of ``world_to_clip`` (the test the pipeline culls with)."""
    from .mesh import frustum_planes

    if not boxes:
        return np.zeros(0, bool)
    planes = frustum_planes(world_to_clip)
    lo = np.array([b.lo for b in boxes], np.float64)
    hi = np.array([b.hi for b in boxes], np.float64)
    normal = planes[:, :3]
    far_corner = np.where(normal[None] >= 0.0, hi[:, None, :], lo[:, None, :])
    dist = np.einsum("rpk,pk->rp", far_corner, normal) + planes[None, :, 3]
    return np.all(dist >= 0.0, axis=1)


def _last_scene(pipeline):
    cache = getattr(pipeline, "_scene_cache", None)
    if cache is None:
        return None, {}
    return cache[0], cache[1] or {}


def _cull_camera(pipeline, scene):
    own = getattr(pipeline, "cull_camera", None)
    return own if own is not None else getattr(scene, "camera", None)


def cull_stats(pipeline) -> CullStats:
    """Terrain regions of the last rendered frame that the culling camera keeps and drops.

    The culling camera is ``pipeline.cull_camera`` when set, else the scene camera.
    """
    scene, meshes = _last_scene(pipeline)
    camera = _cull_camera(pipeline, scene)
    boxes = terrain_boxes(meshes)
    if camera is None or not boxes:
        return CullStats(0, 0)
    w, h = pipeline.size
    visible = box_visibility(boxes, camera_world_to_clip(camera, w / h))
    return CullStats(int(visible.sum()), int((~visible).sum()))


_BOX_EDGES = ((0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7))
_GREEN, _RED, _YELLOW = (40, 230, 60), (235, 40, 40), (250, 220, 40)


def _box_corners(lo, hi) -> np.ndarray:
    pick = [(hi if i & 1 else lo, hi if i & 2 else lo, hi if i & 4 else lo) for i in range(8)]
    corners = [[x[0], y[1], z[2]] for x, y, z in pick]
    return np.array(corners, np.float64)


def _clip_segment(a: np.ndarray, b: np.ndarray):
    """Liang-Barsky in homogeneous clip space against the near, left, right, bottom and top planes."""
    t0, t1 = 0.0, 1.0
    for sign, axis in ((1, 2), (1, 0), (-1, 0), (1, 1), (-1, 1)):
        # Inside where w + sign * coord >= 0.
        da = a[3] + sign * a[axis]
        db = b[3] + sign * b[axis]
        if da < 0 and db < 0:
            return None
        if da < 0 or db < 0:
            t = da / (da - db)
            if da < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 > t1:
                return None
    return a + (b - a) * t0, a + (b - a) * t1


def _project_lines(segments_world: list[tuple[np.ndarray, np.ndarray]], world_to_clip: np.ndarray,
                   size: tuple[int, int]) -> list[list[tuple[float, float]]]:
    w, h = size
    out = []
    for pa, pb in segments_world:
        a = world_to_clip @ np.append(pa, 1.0)
        b = world_to_clip @ np.append(pb, 1.0)
        clipped = _clip_segment(a, b)
        if clipped is None:
            continue
        pts = []
        for c in clipped:
            wc = c[3] if abs(c[3]) > 1e-9 else 1e-9
            x, y = c[0] / wc, c[1] / wc
            pts.append(((x * 0.5 + 0.5) * w, (0.5 - y * 0.5) * h))
        out.append(pts)
    return out


def _frustum_segments(camera, aspect: float) -> list[tuple[np.ndarray, np.ndarray]]:
    inv = np.linalg.inv(camera_world_to_clip(camera, aspect))
    corners = []
    for i in range(8):
        ndc = np.array([1.0 if i & 1 else -1.0, 1.0 if i & 2 else -1.0, 1.0 if i & 4 else -1.0, 1.0])
        p = inv @ ndc
        corners.append(p[:3] / p[3])
    return [(corners[i], corners[j]) for i, j in _BOX_EDGES]


def overlay_regions(image: np.ndarray, boxes: list[RegionBox], visible: np.ndarray, world_to_clip: np.ndarray,
                    frustum: list[tuple[np.ndarray, np.ndarray]] | None = None) -> np.ndarray:
    """Draw region boxes over an image: green where ``visible``, red where culled.

    Args:
        image: ``(H, W, 3|4)`` uint8, top row first (the render).
        boxes: World-space boxes (:func:`terrain_boxes`).
        visible: Per box, kept by the culling camera (:func:`box_visibility`).
        world_to_clip: The render camera's world -> clip matrix (the image's projection).
        frustum: World-space segments of the culling camera's frustum, drawn yellow.

    Returns:
        A new image of the same shape; the lines are clipped at the near plane and the image edge.
    """
    from PIL import Image, ImageDraw

    h, w = image.shape[:2]
    pil = Image.fromarray(np.ascontiguousarray(image[..., :3], dtype=np.uint8), "RGB")
    draw = ImageDraw.Draw(pil)
    width = max(1, round(h / 240))
    # Culled boxes first, so a visible box's edges stay on top where they overlap.
    for want in (False, True):
        for box, keep in zip(boxes, visible):
            if bool(keep) != want:
                continue
            c = _box_corners(box.lo, box.hi)
            for line in _project_lines([(c[i], c[j]) for i, j in _BOX_EDGES], world_to_clip, (w, h)):
                draw.line(line, fill=_GREEN if keep else _RED, width=width)
    for line in _project_lines(frustum or [], world_to_clip, (w, h)):
        draw.line(line, fill=_YELLOW, width=width)
    out = np.array(image, copy=True)
    out[..., :3] = np.asarray(pil)
    return out


def region_overlay(pipeline, image: np.ndarray) -> np.ndarray:
    """The last frame's image with its terrain regions drawn over it (see :func:`overlay_regions`).

    Regions are classified by the culling camera (``pipeline.cull_camera``, else the scene camera)
    and drawn with the scene camera; a separate culling camera's frustum is drawn too.
    """
    scene, meshes = _last_scene(pipeline)
    camera = getattr(scene, "camera", None)
    if camera is None:
        return np.array(image, copy=True)
    w, h = pipeline.size
    aspect = w / h
    boxes = terrain_boxes(meshes)
    cull = _cull_camera(pipeline, scene)
    visible = box_visibility(boxes, camera_world_to_clip(cull, aspect))
    frustum = _frustum_segments(cull, aspect) if cull is not camera else None
    return overlay_regions(image, boxes, visible, camera_world_to_clip(camera, aspect), frustum)
