"""A pack, its quality profiles and a scene set turned into per-pass GPU times and a speed/accuracy table.

`enigma-pack bench` measures the trade a pack's profiles offer: what each costs per pass and per
frame, and how far its image lands from a reference (by default the costliest profile, the closest
the pack gets to its own ground truth). Every profile is built once, every scene rendered with
per-pass timings (GL timer queries on a GPU; finish-and-wall-time on a CPU rasteriser), and the final
images compared with the reference profile's, scene by scene.

The error metric is the golden images' (:mod:`enigma_pack.app.imagediff`): per pixel the largest
|ΔRGB| over the channels, in 0..255; a case reports its mean, the share of pixels off by more than 24,
and the PSNR of the RGB image. :func:`bench_pack` is the service the command calls; nothing here
prints or ends the process.
"""

from __future__ import annotations

import json
import math
import statistics
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np
from enigma_runtime.capture import write_png
from enigma_runtime.context import ContextError, create_context
from enigma_runtime.debug import contact_sheet as runtime_contact_sheet
from enigma_runtime.counters import frame_counters
from enigma_runtime.floors import copy_bandwidth, pass_bytes
from enigma_runtime.mesh import build_scene_meshes
from enigma_runtime.pipeline import Pipeline, PipelineError, material_lookup
from enigma_runtime.timing import pass_key, timing_method_for
from PIL import Image, ImageDraw, ImageFont

from ..build import build_pack
from ..core.diagnostics import Diagnostics, Span
from ..core.manifest import load
from ..resolve.selection import Selection
from .imagediff import PIXEL_TOL, Tolerance, compare, psnr
from .render import DEFAULT_SIZE, NO_GL_HELP, error_diagnostics, load_scene, presented

__all__ = ["PIXEL_TOL", "BenchCase", "BenchFailure", "BenchOutcome", "BenchResult", "ImageError", "bench_pack",
           "contact_sheet", "image_error", "pack_profiles", "profile_label", "run_bench", "tradeoff_plot",
           "write_outputs"]


@dataclass(frozen=True, slots=True)
class ImageError:
    """How far one image is from its reference.

    Attributes:
        mean: Mean over pixels of the largest per-channel |ΔRGB| (0..255).
        share: Share of pixels whose largest |ΔRGB| exceeds :data:`PIXEL_TOL`.
        psnr: Peak signal-to-noise ratio of the RGB image in dB (``inf`` when identical).
    """

    mean: float
    share: float
    psnr: float

    def to_json(self) -> dict:
        return {"mean": self.mean, "share": self.share, "psnr": None if math.isinf(self.psnr) else self.psnr}


def image_error(image: np.ndarray, reference: np.ndarray) -> ImageError:
    """Compare two ``(H, W, ≥3)`` uint8 images of the same size (the golden metric of
    :func:`enigma_pack.app.imagediff.compare`, plus the PSNR)."""
    if image[..., :3].shape != reference[..., :3].shape:
        raise ValueError(f"image sizes differ: {image.shape} vs {reference.shape}")
    c = compare(reference, image, Tolerance(pixel=PIXEL_TOL))
    return ImageError(c.mean, c.share, psnr(image, reference))


@dataclass(slots=True)
class BenchCase:
    """One profile on one scene.

    Attributes:
        profile: Profile name, or None for the pack's default selection.
        scene: Scene name.
        passes: Pass key -> median milliseconds over the measured frames, in pass order.
        wall_ms: Median wall time of a whole ``render`` call (no read-back: the image is read after).
        image: The last frame, ``(H, W, 4)`` uint8.
        error: Against the reference profile's image of the same scene (None until compared).
        bytes: Pass key -> bytes read plus written (``enigma_runtime.floors.pass_bytes``).
        counters: The last measured frame's counters (``enigma_runtime.counters.frame_counters``).
    """

    profile: str | None
    scene: str
    passes: dict[str, float]
    wall_ms: float
    image: np.ndarray
    error: ImageError | None = None
    bytes: dict[str, int] = field(default_factory=dict)
    counters: dict = field(default_factory=dict)

    @property
    def frame_ms(self) -> float:
        return float(sum(self.passes.values()))

    def floor_ms(self, key: str, gbps: float | None) -> float | None:
        """The pass's floor: its bytes (``enigma_runtime.floors.pass_bytes``) at the copy bandwidth."""
        if not gbps or key not in self.bytes:
            return None
        return self.bytes[key] / (gbps * 1e9) * 1e3

    def to_json(self) -> dict:
        return {"profile": self.profile, "scene": self.scene, "frame_ms": self.frame_ms, "wall_ms": self.wall_ms,
                "passes": self.passes, "pass_bytes": self.bytes, "counters": self.counters,
                "error": self.error.to_json() if self.error else None}


@dataclass(slots=True)
class BenchResult:
    """Everything one bench run measured.

    Attributes:
        pack: The pack path as given.
        renderer: GL renderer string.
        method: ``"query"`` or ``"sync"`` (how pass times were taken).
        size: Frame size.
        frames: Measured frames per case (after ``warmup``).
        warmup: Untimed frames rendered first.
        profiles: Profiles in the order given (None = the default selection).
        scenes: Scene names.
        cases: One per (profile, scene).
        reference: The profile the images are compared with.
        failed: Profiles left out because their programs do not run on this driver.
        pass_kinds: Pass key -> kind (``geometry``, ``fullscreen``, …) over every profile.
        copy_gbps: Whole-texture copy bandwidth measured in the same run (GB/s read plus
            written; ``enigma_runtime.floors.copy_bandwidth``), the floors' yardstick.
    """

    pack: str
    renderer: str
    method: str
    size: tuple[int, int]
    frames: int
    warmup: int
    profiles: list[str | None]
    scenes: list[str]
    cases: list[BenchCase] = field(default_factory=list)
    reference: str | None = None
    pass_kinds: dict[str, str] = field(default_factory=dict)
    failed: list[str | None] = field(default_factory=list)
    copy_gbps: float | None = None

    def case(self, profile: str | None, scene: str) -> BenchCase:
        return next(c for c in self.cases if c.profile == profile and c.scene == scene)

    def profile_ms(self, profile: str | None) -> float:
        """Mean frame milliseconds of a profile over the scenes."""
        return statistics.fmean(c.frame_ms for c in self.cases if c.profile == profile)

    def profile_error(self, profile: str | None) -> tuple[float, float, float, float]:
        """(mean |Δ| over scenes, worst scene's mean |Δ|, mean share over tolerance, worst-scene PSNR)."""
        errors = [c.error for c in self.cases if c.profile == profile and c.error is not None]
        if not errors:
            return 0.0, 0.0, 0.0, math.inf
        return (statistics.fmean(e.mean for e in errors), max(e.mean for e in errors),
                statistics.fmean(e.share for e in errors), min(e.psnr for e in errors))

    def by_cost(self) -> list[str | None]:
        """Profiles from the cheapest to the costliest (mean frame time)."""
        return sorted(self.profiles, key=self.profile_ms)

    def pass_order(self) -> list[str]:
        """Every pass key seen, in the order passes run (first profile that has it decides)."""
        order: list[str] = []
        for c in self.cases:
            for key in c.passes:
                if key not in order:
                    order.append(key)
        return order

    def pass_ms(self, profile: str | None, key: str) -> float | None:
        """Mean over scenes of a pass's median ms for a profile (None where the pass did not run)."""
        values = [c.passes[key] for c in self.cases if c.profile == profile and key in c.passes]
        return statistics.fmean(values) if values else None

    def floor_ratio(self, profile: str | None, key: str) -> float | None:
        """Mean over scenes of GPU ms / floor ms of a pass (None where it has no floor)."""
        ratios = []
        for c in self.cases:
            floor = c.floor_ms(key, self.copy_gbps) if c.profile == profile else None
            if floor and key in c.passes:
                ratios.append(c.passes[key] / floor)
        return statistics.fmean(ratios) if ratios else None

    def to_json(self) -> dict:
        return {
            "schema_version": 1,
            "copy_gbps": self.copy_gbps,
            "pack": self.pack,
            "renderer": self.renderer,
            "method": self.method,
            "size": list(self.size),
            "frames": self.frames,
            "warmup": self.warmup,
            "reference": self.reference,
            "failed": [profile_label(p) for p in self.failed],
            "metric": f"per pixel max |ΔRGB| (0..255): mean, share > {PIXEL_TOL}, PSNR over RGB",
            "profiles": [
                {"profile": p, "frame_ms": self.profile_ms(p), "mean_error": self.profile_error(p)[0],
                 "worst_error": self.profile_error(p)[1]}
                for p in self.by_cost()
            ],
            "cases": [c.to_json() for c in self.cases],
        }


def profile_label(profile: str | None) -> str:
    return profile if profile is not None else "default"


def run_bench(pack: Path, profiles: list[str | None], scenes: list, size: tuple[int, int], diags, *,
              frames: int = 3, warmup: int = 1, method: str = "auto", reference: str | None = None,
              defines: dict | None = None, sub_bundle: str | None = None, fullscreen: str = "auto",
              clear: str = "auto", on_case: Callable[[str | None, str], None] | None = None,
              on_error: Callable[[str | None, Exception], None] | None = None) -> BenchResult | None:
    """Build every profile of ``pack`` and render every scene with per-pass timings.

    Args:
        pack: Pack folder or zip.
        profiles: Profiles to measure (None = the default selection).
        scenes: Loaded scenes (``enigma_runtime.scene.Scene``).
        size: Frame size.
        diags: Collects build and runtime diagnostics.
        frames: Measured frames per case; the pass times are their medians.
        warmup: Untimed frames first (compilation and first-use allocation).
        method: ``auto``, ``query`` or ``sync`` (``Pipeline.timing_method``).
        reference: The profile images are compared with; default the costliest measured.
        defines: Options set on top of every profile.
        sub_bundle: Sub-bundle to build.
        fullscreen: How eligible fullscreen passes run (``auto``, ``fragment``, ``compute``).
        clear: How per-frame clears are issued (``auto``, ``framebuffer``, ``teximage``, ``compute``).
        on_case: Called after each (profile, scene) case, for progress.
        on_error: Called with (profile, PipelineError) for a profile whose programs do not compile
            or link here; the profile is then left out (``result.failed``) and the run goes on.
            Without it the error is raised.

    Returns:
        The result, or None when a profile failed to build (the errors are in ``diags``).

    Raises:
        enigma_runtime.context.ContextError: No OpenGL context.
        enigma_runtime.pipeline.PipelineError: A pass failed on the driver.
    """
    gl = create_context()
    try:
        return _run(gl, pack, profiles, scenes, size, diags, frames, warmup, method, reference, defines,
                    sub_bundle, fullscreen, clear, on_case, on_error)
    finally:
        gl.release()


def _run(gl, pack, profiles, scenes, size, diags, frames, warmup, method, reference, defines, sub_bundle,
         fullscreen, clear, on_case, on_error):
    result = BenchResult(str(pack), str(gl.info.get("GL_RENDERER", "?")), method, tuple(size), frames, warmup,
                         list(profiles), [s.name for s in scenes])
    meshes: dict = {}
    with tempfile.TemporaryDirectory(prefix="enigma-bench-") as tmp:
        for i, profile in enumerate(profiles):
            out = Path(tmp) / f"p{i}"
            built = build_pack(pack, out, Selection(profile=profile, defines=dict(defines or {}), sub_bundle=sub_bundle))
            diags.extend(built.diagnostics)
            if not built.ok:
                return None
            manifest = load(out)
            try:
                pipe = Pipeline.from_manifest(manifest, out, gl, tuple(size), diagnostics=diags, fullscreen=fullscreen,
                                              clear=clear)
            except PipelineError as exc:
                # One profile that does not run on this driver must not hide the others' numbers.
                if on_error is None:
                    raise
                on_error(profile, exc)
                result.failed.append(profile)
                for scene in scenes:
                    if on_case is not None:
                        on_case(profile, scene.name)
                continue
            pipe.timing_method = method
            try:
                for index, spec in enumerate(pipe.passes):
                    result.pass_kinds.setdefault(pass_key(pipe.passes, index), str(spec.get("kind", "")))
                lookup = material_lookup(manifest["materials"])
                spr = float(manifest["settings"].get("sunPathRotation", 0.0) or 0.0)
                for scene in scenes:
                    key = (scene.name, spr, json.dumps(manifest["materials"], sort_keys=True))
                    if key not in meshes:
                        meshes[key] = build_scene_meshes(scene, lookup, sun_path_rotation=spr)
                    case = _measure(pipe, scene, meshes[key], profile, frames, warmup)
                    case.bytes = pass_bytes(pipe)
                    case.counters = frame_counters(pipe, shadow_coverage=True)
                    result.cases.append(case)
                    if result.copy_gbps is None:
                        result.copy_gbps = copy_bandwidth(gl, tuple(size), timing_method_for(gl)
                                                          if method == "auto" else method)
                    if result.method == "auto":
                        # What `auto` measured with: the pipeline chose it for this context.
                        result.method = timing_method_for(gl)
                    if on_case is not None:
                        on_case(profile, scene.name)
            finally:
                pipe.release()
    result.profiles = [p for p in result.profiles if p not in result.failed]
    if not result.profiles:
        return result
    if reference in result.failed:
        reference = None
    result.reference = reference if reference is not None else max(result.profiles, key=result.profile_ms)
    for case in result.cases:
        case.error = image_error(case.image, result.case(result.reference, case.scene).image)
    return result


def _measure(pipe, scene, meshes, profile, frames: int, warmup: int) -> BenchCase:
    for _ in range(warmup):
        pipe.render(scene, meshes=meshes, read="none")
    samples: dict[str, list[float]] = {}
    walls: list[float] = []
    for _ in range(max(1, frames)):
        # The wall time is the frame's: nothing is read back until the measured frames are done.
        start = time.perf_counter()
        pipe.render(scene, meshes=meshes, timings=True, read="none")
        walls.append((time.perf_counter() - start) * 1e3)
        for key, ms in (pipe.last_timings or {}).items():
            samples.setdefault(key, []).append(ms)
    image = pipe.read_output()
    passes = {key: statistics.median(v) for key, v in samples.items()}
    return BenchCase(profile, scene.name, passes, statistics.median(walls), presented(image))


# -- pictures ------------------------------------------------------------------------------------

_PALETTE = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75),
            (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207), (0, 0, 128), (128, 128, 0)]


def tradeoff_plot(result: BenchResult, path: Path, size: tuple[int, int] = (720, 440)) -> Path:
    """Draw frame time (x) against error vs the reference (y): one faint line per scene through
    the profiles in cost order, and the mean over scenes as labelled points. Written as a PNG."""
    w, h = size
    left, right, top, bottom = 70, 30, 40, 60
    img = Image.new("RGB", size, (255, 255, 255))
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    order = result.by_cost()
    max_ms = max(result.profile_ms(p) for p in order) or 1.0
    max_ms = max([max_ms] + [c.frame_ms for c in result.cases])
    max_err = max([1.0] + [c.error.mean for c in result.cases if c.error is not None])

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
    draw.text((8, top - 28), f"mean |dRGB| vs {profile_label(result.reference)} (0..255)", fill=(0, 0, 0), font=font)
    draw.text((w - right - 300, top - 28), f"{Path(result.pack).name} on {result.renderer[:34]}", fill=(90, 90, 90), font=font)
    # One line per scene.
    for i, scene in enumerate(result.scenes):
        colour = _PALETTE[i % len(_PALETTE)]
        faint = tuple(int(c + (255 - c) * 0.55) for c in colour)
        pts = [xy(result.case(p, scene).frame_ms, result.case(p, scene).error.mean) for p in order]
        if len(pts) > 1:
            draw.line(pts, fill=faint, width=1)
        for x, y in pts:
            draw.ellipse([x - 2, y - 2, x + 2, y + 2], fill=faint)
    # The mean over scenes, labelled.
    means = [xy(result.profile_ms(p), result.profile_error(p)[0]) for p in order]
    if len(means) > 1:
        draw.line(means, fill=(0, 0, 0), width=2)
    for p, (x, y) in zip(order, means):
        draw.ellipse([x - 4, y - 4, x + 4, y + 4], fill=(0, 0, 0))
        draw.text((x + 6, y - 14), profile_label(p), fill=(0, 0, 0), font=font)
    # Legend of scenes.
    for i, scene in enumerate(result.scenes[: len(_PALETTE)]):
        colour = _PALETTE[i % len(_PALETTE)]
        y = top + 4 + 12 * i
        draw.line([(w - right - 190, y + 5), (w - right - 175, y + 5)], fill=colour, width=2)
        draw.text((w - right - 170, y), scene[:28], fill=(60, 60, 60), font=font)
    path.parent.mkdir(parents=True, exist_ok=True)
    img.save(path)
    return path


def _ticks(span: float) -> list[float]:
    """About five round tick values from 0 to ``span``."""
    if span <= 0:
        return [0.0]
    raw = span / 5
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 5, 10) if m * mag >= raw)
    return [round(i * step, 10) for i in range(int(span / step) + 1)]




def contact_sheet(result: BenchResult, path: Path) -> Path:
    """Every case's image in a grid (the runtime's contact sheet): profiles (cheapest first) as rows,
    scenes as columns, each labelled with its profile, frame ms, mean error and scene."""
    w, _ = result.size
    chars = max(4, w // 6)
    images = []
    for profile in result.by_cost():
        head = f"{profile_label(profile)} {result.profile_ms(profile):.1f} ms |d| {result.profile_error(profile)[0]:.1f}"
        for scene in result.scenes:
            images.append((f"{head[:chars]}\n{scene[:chars]}", result.case(profile, scene).image[..., :3]))
    sheet = runtime_contact_sheet(images, columns=len(result.scenes), cell=tuple(result.size))
    path.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(path)
    return path


# -- the service ---------------------------------------------------------------------------------


class BenchFailure(Enum):
    """Why a bench run measured nothing (or not every profile); the value is the reason in words."""

    NO_SCENE = "no scene"
    AMBIGUOUS_SCENES = "ambiguous scenes"
    PACK_ERRORS = "the pack has errors"
    NO_REFERENCE = "no reference"
    NO_GL = "no OpenGL"
    PIPELINE = "the pipeline did not run"
    PROFILE_ERRORS = "a profile has errors"
    NO_PROFILE = "no profile runs on this driver"


@dataclass
class BenchOutcome:
    """What :func:`bench_pack` found.

    Attributes:
        result: The measurements (None when nothing was measured).
        diagnostics: Scene, build and runtime diagnostics, in the order found.
        failure: Why nothing (or nothing usable) was measured; None when ``result`` holds at least one
            profile (``result.failed`` may still list profiles that did not run).
    """

    result: BenchResult | None
    diagnostics: Diagnostics
    failure: BenchFailure | None = None


def pack_profiles(pack: Path, diags: Diagnostics) -> list[str | None] | None:
    """The pack's `profile.*` names (None alone when it declares none); None after build errors."""
    with tempfile.TemporaryDirectory(prefix="enigma-bench-") as tmp:
        result = build_pack(pack, Path(tmp) / "m", Selection())
        if not result.ok:
            diags.extend(result.diagnostics)
            return None
        names = list((load(Path(tmp) / "m").get("options") or {}).get("profiles") or [])
    return names or [None]


def bench_pack(pack: Path, scene_specs: tuple[str | None, ...] = (None,), profiles: tuple[str, ...] = (),
               size: tuple[int, int] | None = None, *, frames: int = 3, warmup: int = 1, method: str = "auto",
               reference: str | None = None, defines: dict | None = None, fullscreen: str = "auto",
               clear: str = "auto", on_case: Callable[[str | None, str], None] | None = None,
               on_start: Callable[[int], None] | None = None) -> BenchOutcome:
    """Load the scenes, pick the profiles and measure them (:func:`run_bench`).

    Args:
        pack: Pack folder or zip.
        scene_specs: Built-in scene names or scene files (None: the default scene).
        profiles: Profiles to measure (none: every ``profile.*`` of the pack).
        size: Frame size (None: :data:`enigma_pack.app.render.DEFAULT_SIZE`).
        frames, warmup, method, reference, defines, fullscreen, clear, on_case: As for :func:`run_bench`.
        on_start: Called with the number of (profile, scene) cases once they are known.
    """
    diags = Diagnostics()
    scenes = []
    for spec in scene_specs or (None,):
        scene = load_scene(spec, diags)
        if scene is None:
            return BenchOutcome(None, diags, BenchFailure.NO_SCENE)
        scenes.append(scene)
    names = [s.name for s in scenes]
    if len(set(names)) != len(names):
        diags.emit("EP520", None, "Two scenes share the name `" + next(n for n in names if names.count(n) > 1) + "`",
                   help="Give each scene file its own `name:`")
        return BenchOutcome(None, diags, BenchFailure.AMBIGUOUS_SCENES)
    chosen: list[str | None] = list(profiles)
    if not chosen:
        found = pack_profiles(pack, diags)
        if found is None:
            return BenchOutcome(None, diags, BenchFailure.PACK_ERRORS)
        chosen = found
    if reference is not None and reference not in chosen:
        diags.emit("EP521", None, f"Reference profile `{reference}` is not among the measured profiles",
                   help="Measure it too: add `--profile " + reference + "`")
        return BenchOutcome(None, diags, BenchFailure.NO_REFERENCE)
    if on_start is not None:
        on_start(len(chosen) * len(scenes))

    def failed(profile, exc) -> None:
        for d in error_diagnostics(exc):
            diags.emit(d.code, d.span, f"Profile `{profile_label(profile)}`: {d.message}", help=d.help, notes=d.notes)

    try:
        result = run_bench(pack, chosen, scenes, size or DEFAULT_SIZE, diags, frames=frames, warmup=warmup,
                           method=method, reference=reference, defines=defines, fullscreen=fullscreen,
                           clear=clear, on_case=on_case, on_error=failed)
    except ContextError as exc:
        diags.emit("EP430", None, str(exc), help=NO_GL_HELP)
        return BenchOutcome(None, diags, BenchFailure.NO_GL)
    except PipelineError as exc:
        for d in error_diagnostics(exc):
            diags.emit(d.code, d.span, d.message, help=d.help, notes=d.notes)
        return BenchOutcome(None, diags, BenchFailure.PIPELINE)
    if result is None:
        return BenchOutcome(None, diags, BenchFailure.PROFILE_ERRORS)
    if not result.profiles:
        return BenchOutcome(result, diags, BenchFailure.NO_PROFILE)
    return BenchOutcome(result, diags)


def write_outputs(result: BenchResult, plot: Path, images_dir: Path | None, json_out: Path | None,
                  diags: Diagnostics) -> list[Path] | None:
    """Write the trade-off plot, the renders with their contact sheet (``images_dir``) and the JSON;
    the files written, or None after an EP522 diagnostic."""
    written = []
    try:
        written.append(tradeoff_plot(result, plot))
        if images_dir is not None:
            for case in result.cases:
                write_png(case.image, images_dir / profile_label(case.profile) / f"{case.scene}.png")
            written.append(contact_sheet(result, images_dir / "sheet.png"))
        if json_out is not None:
            json_out.parent.mkdir(parents=True, exist_ok=True)
            json_out.write_text(json.dumps(result.to_json(), indent=2) + "\n")
            written.append(json_out)
    except OSError as exc:
        diags.emit("EP522", Span(str(getattr(exc, "filename", "") or plot), 1, 1),
                   f"Cannot write bench output: {exc.strerror or exc}")
        return None
    return written
