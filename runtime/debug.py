"""Turn a running pipeline into debug output: target dumps, a NaN/Inf tracer (timings and region overlays re-exported).

The pipeline calls *observers* after every pass and once at the end of a frame
(``Pipeline.observers``; each has ``after_pass(pipeline, index, spec)`` and ``after_frame(pipeline)``):

* :class:`TargetDumper` writes every target a pass wrote as a PNG, every allocated target at the end,
  and a labelled contact sheet of all of them (``enigma-pack render --dump-targets DIR``);
* :class:`FiniteChecker` reads back the float targets a pass wrote and reports the first pass and
  target holding NaN or Inf (EP444, ``--check-finite``).

Pass timings (:class:`PassTimer`, :func:`render_frames`, :func:`timings_table`) live in
:mod:`enigma_runtime.timing` and the terrain culling regions (:func:`terrain_boxes`,
:func:`cull_stats`, :func:`region_overlay`) in :mod:`enigma_runtime.regions`; both are re-exported here.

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
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from enigma_pack.core.diagnostics import Span
from enigma_pack.core.vocabulary import image_target

from .capture import read_rgba8, read_texture, write_png
from .formats import layout_for
from .regions import (
    CullStats,
    RegionBox,
    box_visibility,
    camera_world_to_clip,
    cull_stats,
    overlay_regions,
    region_overlay,
    terrain_boxes,
)
from .timing import PassTimer, render_frames, timing_method_for, timings_table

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
    "timing_method_for",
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
        scene = pipeline.scene_meshes
        gpu = scene.gpu if scene else {}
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
            name = image_target(image)
            if name is not None and targets.has(name):
                side = (spec.get("reads") or {}).get(name) or pipeline.progress.latest.get(name, "main")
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
        return read_rgba8(pipeline.output.ensure()).astype(np.float32) / 255.0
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
        data = _read(pipeline, name, side)
        near = far = None
        frame = pipeline.frame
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
        if not self._failed and pipeline.output.texture is not None:
            self._write(pipeline, end, "end", OUTPUT, "main")
        if self._failed or not self._views:
            return
        path = self.directory / "contact_sheet.png"
        sheet = np.asarray(contact_sheet(self._views))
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


def _packs_bits(pipeline, program: str) -> bool:
    """Whether a stage of ``program`` makes floats from bit patterns (``uintBitsToFloat``,
    ``intBitsToFloat``): its NaN may be packed data rather than a fault."""
    record = (pipeline.manifest.get("programs") or {}).get(program) or {}
    for stage in (record.get("stages") or {}).values():
        path = stage.get("path")
        if not path:
            continue
        try:
            text = (pipeline.root / path).read_text(encoding="utf-8", errors="replace")
        except OSError:
            continue
        if "BitsToFloat" in text:
            return True
    return False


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
                *([(f"`{f.program}` makes floats from bit patterns (`uintBitsToFloat`/`intBitsToFloat`): if "
                    f"`{f.target}` holds packed bits, these NaN are data, not a fault (`check --nonfinite warn` "
                    "judges such a pack by its image)")] if _packs_bits(pipeline, f.program) else []),
            ],
        )


def _number(v: float) -> str:
    if math.isnan(v):
        return "NaN"
    if math.isinf(v):
        return "Inf" if v > 0 else "-Inf"
    return f"{v:.6g}"
