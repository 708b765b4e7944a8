"""A pack, its quality profiles (or variants of one) and a scene set turned into per-pass GPU times
and a speed/accuracy table.

`enigma-pack bench` measures the trade a pack offers: what each variant costs per pass and per
frame, and how far its image lands from a reference. The variants
(:mod:`enigma_pack.app.bench_variants`) are the pack's profiles, one option swept over its values
(``--sweep``) or effects turned off one at a time (``--ablate``); the reference is a measured
variant (by default the richest: most effects on, then most samples) or the *converged* reference — the profile asking for the most
samples with every sample count at its maximum, supersampled and, when the image moves from frame
to frame, accumulated — so that every profile, the costliest included, gets a true error. Every
variant is built once, every scene rendered with per-pass timings (GL timer queries on a GPU;
finish-and-wall-time on a CPU rasteriser), and the final images compared with the reference's,
scene by scene.

The error metrics: LDR-FLIP's perceived difference (:mod:`enigma_pack.app.flip`, mean over the
image, 0..1) and the golden images' metric (:mod:`enigma_pack.app.imagediff`): per pixel the
largest |ΔRGB| over the channels, in 0..255, its mean, the share of pixels off by more than 24,
and the PSNR of the RGB image. :func:`bench_pack` is the service the command calls; nothing here
prints or ends the process; :mod:`enigma_pack.app.bench_plot` draws the pictures.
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
from enigma_runtime.counters import frame_counters
from enigma_runtime.floors import copy_bandwidth, pass_bytes
from enigma_runtime.mesh import build_scene_meshes
from enigma_runtime.pipeline import Pipeline, PipelineError, material_lookup
from enigma_runtime.timing import pass_key, timing_method_for

from ..build import build_pack
from ..core.diagnostics import Diagnostics, Span
from ..core.manifest import load
from ..resolve.selection import Selection
from .bench_plot import contact_sheet, sweep_plot, tradeoff_plot
from .bench_variants import (
    Variant,
    ablation_variants,
    converged_variant,
    knee,
    pareto_front,
    profile_variants,
    sample_options,
    sweep_variants,
)
from .flip import flip_heat_map, flip_map, flip_mean
from .glworker import COMPILE_STEP, call_limited, died_diagnostic, stopped_diagnostic
from .imagediff import PIXEL_TOL, Tolerance, compare, psnr
from .render import DEFAULT_SIZE, NO_GL_HELP, error_diagnostics, load_scene, pass_hook, pass_named, presented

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
        flip: Mean LDR-FLIP error in 0..1 (:mod:`enigma_pack.app.flip`; perceived difference).
    """

    mean: float
    share: float
    psnr: float
    flip: float = 0.0

    def to_json(self) -> dict:
        return {"mean": self.mean, "share": self.share, "psnr": None if math.isinf(self.psnr) else self.psnr,
                "flip": self.flip}


def image_error(image: np.ndarray, reference: np.ndarray) -> ImageError:
    """Compare two ``(H, W, ≥3)`` uint8 images of the same size (the golden metric of
    :func:`enigma_pack.app.imagediff.compare`, plus the PSNR)."""
    if image[..., :3].shape != reference[..., :3].shape:
        raise ValueError(f"image sizes differ: {image.shape} vs {reference.shape}")
    c = compare(reference, image, Tolerance(pixel=PIXEL_TOL))
    return ImageError(c.mean, c.share, psnr(image, reference), flip_mean(reference, image) if c.max else 0.0)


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
        variants: Label -> the :class:`~enigma_pack.app.bench_variants.Variant` measured.
        reference_made: How the reference was made, in words.
        kind: ``profiles``, ``sweep`` or ``ablation`` (what the variants are).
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
    variants: dict[str, Variant] = field(default_factory=dict)
    reference_made: str = ""
    kind: str = "profiles"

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

    def profile_flip(self, profile: str | None) -> float:
        """Mean FLIP over the scenes of a profile (0 when nothing was compared)."""
        errors = [c.error.flip for c in self.cases if c.profile == profile and c.error is not None]
        return statistics.fmean(errors) if errors else 0.0

    def by_cost(self) -> list[str | None]:
        """Measured variants (the converged reference apart) from the cheapest to the costliest."""
        return sorted(self.profiles, key=self.profile_ms)

    def front(self) -> list[str | None]:
        """The Pareto front of (frame ms, mean FLIP) over :meth:`by_cost`, fastest first."""
        order = self.by_cost()
        points = [(self.profile_ms(p), self.profile_flip(p)) for p in order]
        return [order[i] for i in pareto_front(points)]

    def sweep_pass(self) -> str | None:
        """For a sweep: the pass whose time follows the swept values most closely (rank correlation
        with their order, then spread) — the pass the option drives; None for other runs."""
        if self.kind != "sweep" or len(self.profiles) < 2:
            return None
        best, best_key = None, None
        n = len(self.profiles)
        for key in self.pass_order():
            ms = [self.pass_ms(p, key) for p in self.profiles]
            if any(v is None for v in ms):
                continue
            ranks = sorted(range(n), key=lambda i: ms[i])
            rank_of = {i: r for r, i in enumerate(ranks)}
            rho = 1 - 6 * sum((rank_of[i] - i) ** 2 for i in range(n)) / (n * (n * n - 1))
            score = (round(rho, 6), max(ms) - min(ms))
            if best is None or score > best:
                best, best_key = score, key
        return best_key

    def knee(self) -> str | None:
        """The front's knee (:func:`~enigma_pack.app.bench_variants.knee`), None for fewer than three."""
        order = self.by_cost()
        points = [(self.profile_ms(p), self.profile_flip(p)) for p in order]
        k = knee(points, pareto_front(points))
        return order[k] if k is not None else None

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
            "reference_made": self.reference_made,
            "kind": self.kind,
            "sweep_pass": self.sweep_pass(),
            "failed": [profile_label(p) for p in self.failed],
            "metric": (f"per pixel max |ΔRGB| (0..255): mean, share > {PIXEL_TOL}, PSNR over RGB; "
                       "FLIP: mean LDR-FLIP (0..1) at 67 pixels per degree"),
            "profiles": [
                {"profile": p, "frame_ms": self.profile_ms(p), "mean_error": self.profile_error(p)[0],
                 "worst_error": self.profile_error(p)[1], "flip": self.profile_flip(p),
                 "defines": dict(self.variants[p].defines) if p in self.variants else {},
                 "pareto": p in self.front(), "knee": p == self.knee()}
                for p in self.by_cost()
            ],
            "cases": [c.to_json() for c in self.cases],
        }


def profile_label(profile: str | None) -> str:
    return profile if profile is not None else "default"


def run_bench(pack: Path, profiles: list, scenes: list, size: tuple[int, int], diags, *,
              frames: int = 3, warmup: int = 1, method: str = "auto", reference: str | None = None,
              defines: dict | None = None, sub_bundle: str | None = None, fullscreen: str = "auto",
              clear: str = "auto", supersample: int = 2, accumulate: int | None = None, kind: str = "profiles",
              on_case: Callable[[str | None, str], None] | None = None,
              on_error: Callable[[str | None, Exception], None] | None = None,
              watchdog=None) -> BenchResult | None:
    """Build every variant of ``pack`` and render every scene with per-pass timings.

    Args:
        pack: Pack folder or zip.
        profiles: Profiles to measure (names; None = the default selection) or
            :class:`~enigma_pack.app.bench_variants.Variant` records (sweeps, ablations).
        scenes: Loaded scenes (``enigma_runtime.scene.Scene``).
        size: Frame size.
        diags: Collects build and runtime diagnostics.
        frames: Measured frames per case; the pass times are their medians.
        warmup: Untimed frames first (compilation and first-use allocation).
        method: ``auto``, ``query`` or ``sync`` (``Pipeline.timing_method``).
        reference: The variant images are compared with; default the richest measured (most
            effects on, then samples, then time); ``converged`` builds the converged reference from it
            (:func:`~enigma_pack.app.bench_variants.converged_variant`).
        defines: Options set on top of every variant.
        sub_bundle: Sub-bundle to build.
        fullscreen: How eligible fullscreen passes run (``auto``, ``fragment``, ``compute``).
        clear: How per-frame clears are issued (``auto``, ``framebuffer``, ``teximage``, ``compute``).
        supersample: The converged reference's supersampling factor per axis.
        accumulate: Frames the converged reference averages; None: 8 when the pack's image moves
            from one frame to the next, else 1.
        kind: What the variants are (``profiles``, ``sweep``, ``ablation``), for the output.
        on_case: Called after each (variant, scene) case, for progress.
        on_error: Called with (variant, PipelineError) for a variant whose programs do not compile
            or link here; the variant is then left out (``result.failed``) and the run goes on.
            Without it the error is raised.
        watchdog: A :class:`~enigma_pack.app.glworker.ChildWatch` armed for the compile and every
            pass (``bench --timeout``, in a child process), disarmed between them.

    Returns:
        The result, or None when a variant failed to build (the errors are in ``diags``).

    Raises:
        enigma_runtime.context.ContextError: No OpenGL context.
        enigma_runtime.pipeline.PipelineError: A pass failed on the driver.
    """
    variants = [v if isinstance(v, Variant) else profile_variants([v])[0] for v in profiles]
    gl = create_context()
    try:
        run = _Run(gl, pack, scenes, tuple(size), diags, frames, warmup, method, dict(defines or {}), sub_bundle,
                   fullscreen, clear, on_case, on_error, watchdog)
        return run.measure(variants, reference, supersample, accumulate, kind)
    finally:
        gl.release()


class _Run:
    """One bench run on one context: builds, pipelines, meshes and the cases measured."""

    def __init__(self, gl, pack, scenes, size, diags, frames, warmup, method, defines, sub_bundle, fullscreen,
                 clear, on_case, on_error, watchdog=None) -> None:
        self.gl, self.pack, self.scenes, self.size, self.diags = gl, pack, scenes, size, diags
        self.frames, self.warmup, self.method, self.defines = frames, warmup, method, defines
        self.sub_bundle, self.fullscreen, self.clear = sub_bundle, fullscreen, clear
        self.on_case, self.on_error = on_case, on_error
        self.watchdog = watchdog
        self.meshes: dict = {}
        self.options: dict[str, dict] = {}  # variant label -> the manifest's options record
        self.builds: list[Path] = []

    def measure(self, variants: list[Variant], reference, supersample, accumulate, kind) -> BenchResult | None:
        gl = self.gl
        result = BenchResult(str(self.pack), str(gl.info.get("GL_RENDERER", "?")), self.method, self.size,
                             self.frames, self.warmup, [v.label for v in variants], [s.name for s in self.scenes],
                             kind=kind)
        with tempfile.TemporaryDirectory(prefix="enigma-bench-") as tmp:
            self.tmp = Path(tmp)
            for v in variants:
                result.variants[v.label] = v
                if not self._variant(v, result):
                    return None
            result.profiles = [p for p in result.profiles if p not in result.failed]
            if not result.profiles:
                return result
            if reference in result.failed:
                reference = None
            # The richest variant — the most effects on, then the most samples asked for, then the
            # slowest — not the slowest alone: three noisy frames once made a cheaper profile the
            # reference on a small pack.
            costliest = max(result.profiles, key=lambda p: (self._richness(p), result.profile_ms(p)))
            if reference == "converged":
                base = result.variants[costliest]
                frames = accumulate if accumulate is not None else (8 if self._moves(base) else 1)
                ref = converged_variant(base.profile, self.options.get(costliest, {}), supersample, frames)
                ref = Variant(ref.label, ref.profile, tuple(sorted({**dict(base.defines), **dict(ref.defines)}.items())),
                              ref.supersample, ref.accumulate, "reference")
                result.variants[ref.label] = ref
                if not self._variant(ref, result) or ref.label in result.failed:
                    return None
                result.reference = ref.label
                result.reference_made = f"converged: {ref.describe()} (from {costliest}, the richest measured)"
            else:
                result.reference = reference if reference is not None else costliest
                result.reference_made = (f"the profile {result.reference}" if reference is not None
                                         else f"the richest measured (most effects on, then samples), "
                                              f"{result.reference}")
        for case in result.cases:
            case.error = image_error(case.image, result.case(result.reference, case.scene).image)
        return result

    def _richness(self, label: str) -> tuple[int, float]:
        """(boolean options on, :meth:`_sample_share`) of a built variant: how much it asks for."""
        options = self.options.get(label, {})
        values = options.get("values") or {}
        on = sum(1 for name in options.get("booleans") or [] if str(values.get(name, "")).lower() == "true")
        return on, self._sample_share(label)

    def _sample_share(self, label: str) -> float:
        """How much of the sample-count options' largest values a built variant asks for (0..n)."""
        options = self.options.get(label, {})
        values = options.get("values") or {}
        total = 0.0
        for name, top in sample_options(options).items():
            try:
                total += float(values.get(name, 0)) / float(top) if float(top) else 0.0
            except (TypeError, ValueError):
                continue
        return total

    def _build(self, v: Variant, scene_options: dict | None = None):
        out = self.tmp / f"v{len(self.builds)}"
        self.builds.append(out)
        # A scene's options sit under `-D` and the variant's own (a sweep's value wins).
        defines = {**(scene_options or {}), **self.defines, **dict(v.defines)}
        selection = Selection(profile=v.profile, defines=defines, sub_bundle=self.sub_bundle)
        built = build_pack(self.pack, out, selection)
        self.diags.extend(built.diagnostics)
        if not built.ok:
            return None
        manifest = load(out)
        if not scene_options:
            self.options[v.label] = manifest.get("options") or {}
        return manifest, out

    def _pipeline(self, v: Variant, manifest: dict, out: Path):
        size = (self.size[0] * v.supersample, self.size[1] * v.supersample)
        dog = self.watchdog
        if dog is not None:
            dog.root = out  # what a report names the program's line from
            dog.arm(COMPILE_STEP)
        try:
            pipe = Pipeline.from_manifest(manifest, out, self.gl, size, diagnostics=self.diags,
                                          fullscreen=self.fullscreen, clear=self.clear)
        finally:
            if dog is not None:
                dog.disarm()
        pipe.timing_method = self.method
        if dog is not None:
            # Each pass finished before the next is named, so a report blames the pass that
            # overran (the frame's wall time then holds the gaps; per-pass GPU times do not).
            pipe.pass_hook = pass_hook(pipe, self.gl, watch=dog.arm)
        return pipe

    def _scene_meshes(self, manifest: dict, scene):
        lookup = material_lookup(manifest["materials"])
        spr = float(manifest["settings"].get("sunPathRotation", 0.0) or 0.0)
        key = (scene.name, spr, json.dumps(manifest["materials"], sort_keys=True))
        if key not in self.meshes:
            self.meshes[key] = build_scene_meshes(scene, lookup, sun_path_rotation=spr)
        return self.meshes[key]

    def _variant(self, v: Variant, result: BenchResult) -> bool:
        """Measure one variant on every scene (scenes with ``options:`` on a build of their own,
        one per set of options); False after build errors."""
        groups: dict[tuple, list] = {}
        for scene in self.scenes:
            groups.setdefault(tuple(getattr(scene, "options", ()) or ()), []).append(scene)
        cases: dict[str, BenchCase] = {}
        for options, scenes in groups.items():
            built = self._build(v, dict(options))
            if built is None:
                return False
            manifest, out = built
            try:
                pipe = self._pipeline(v, manifest, out)
            except PipelineError as exc:
                # One variant that does not run on this driver must not hide the others' numbers.
                if self.on_error is None:
                    raise
                self.on_error(v.label, exc)
                result.failed.append(v.label)
                for scene in self.scenes:
                    if self.on_case is not None:
                        self.on_case(v.label, scene.name)
                return True
            try:
                for index, spec in enumerate(pipe.passes):
                    result.pass_kinds.setdefault(pass_key(pipe.passes, index), str(spec.get("kind", "")))
                for scene in scenes:
                    meshes = self._scene_meshes(manifest, scene)
                    if self.watchdog is not None and pipe.passes:
                        self.watchdog.arm(*pass_named(pipe.passes, 0))
                    try:
                        case = _measure(pipe, scene, meshes, v, self.frames, self.warmup)
                    finally:
                        if self.watchdog is not None:
                            self.watchdog.disarm()
                    case.bytes = pass_bytes(pipe)
                    case.counters = frame_counters(pipe, shadow_coverage=True)
                    cases[scene.name] = case
                    if result.copy_gbps is None:
                        result.copy_gbps = copy_bandwidth(self.gl, self.size, timing_method_for(self.gl)
                                                          if self.method == "auto" else self.method)
                    if result.method == "auto":
                        # What `auto` measured with: the pipeline chose it for this context.
                        result.method = timing_method_for(self.gl)
                    if self.on_case is not None:
                        self.on_case(v.label, scene.name)
            finally:
                pipe.release()
        result.cases.extend(cases[scene.name] for scene in self.scenes)
        return True

    def _moves(self, v: Variant) -> bool:
        """Whether the variant's image changes from one frame to the next (temporal noise) on the
        first scene, after its warm-up."""
        built = self._build(Variant("probe", v.profile, v.defines))
        if built is None:
            return False
        manifest, out = built
        pipe = self._pipeline(Variant("probe"), manifest, out)
        try:
            scene = self.scenes[0]
            meshes = self._scene_meshes(manifest, scene)
            for _ in range(max(1, self.warmup)):
                pipe.render(scene, meshes=meshes, read="none")
            a = pipe.render(scene, meshes=meshes)
            b = pipe.render(scene, meshes=meshes)
            return not np.array_equal(a, b)
        finally:
            pipe.release()


def _linear(image: np.ndarray) -> np.ndarray:
    c = image[..., :3].astype(np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _srgb(linear: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    c = np.clip(linear, 0.0, 1.0)
    c = np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)
    rgb = np.clip(np.round(c * 255.0), 0, 255).astype(np.uint8)
    return np.concatenate([rgb, alpha[..., None]], axis=-1)


def downsample(image: np.ndarray, factor: int) -> np.ndarray:
    """An ``(H·f, W·f, 4)`` uint8 image box-filtered to ``(H, W, 4)`` in linear light (alpha kept opaque)."""
    if factor <= 1:
        return image
    h, w = image.shape[0] // factor, image.shape[1] // factor
    lin = _linear(image[: h * factor, : w * factor]).reshape(h, factor, w, factor, 3).mean(axis=(1, 3))
    return _srgb(lin, np.full((h, w), 255, np.uint8))


def _measure(pipe, scene, meshes, variant: Variant, frames: int, warmup: int) -> BenchCase:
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
    image = presented(pipe.read_output())
    if variant.accumulate > 1:
        total = _linear(image)
        for _ in range(variant.accumulate - 1):
            total += _linear(presented(pipe.render(scene, meshes=meshes)))
        image = _srgb(total / variant.accumulate, np.full(image.shape[:2], 255, np.uint8))
    passes = {key: statistics.median(v) for key, v in samples.items()}
    return BenchCase(variant.label, scene.name, passes, statistics.median(walls), downsample(image, variant.supersample))


# -- the service ---------------------------------------------------------------------------------


class BenchFailure(Enum):
    """Why a bench run measured nothing (or not every profile); the value is the reason in words."""

    TIMEOUT = "a pass ran past the time limit"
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
               clear: str = "auto", sweep: tuple[str, list[str]] | None = None, ablate: tuple[str, ...] = (),
               supersample: int = 2, accumulate: int | None = None,
               on_case: Callable[[str | None, str], None] | None = None,
               on_start: Callable[[int], None] | None = None, watchdog=None) -> BenchOutcome:
    """Load the scenes, pick the variants and measure them (:func:`run_bench`).

    Args:
        pack: Pack folder or zip.
        scene_specs: Built-in scene names or scene files (None: the default scene).
        profiles: Profiles to measure (none: every ``profile.*`` of the pack); with ``sweep`` or
            ``ablate``, at most one: the base the option is changed on (none: the default selection).
        size: Frame size (None: :data:`enigma_pack.app.render.DEFAULT_SIZE`).
        sweep: ``(OPTION, values)``: the base with OPTION at each value
            (:func:`~enigma_pack.app.bench_variants.sweep_variants`).
        ablate: Effects (boolean options) turned off one at a time on the base; the base is then
            the reference unless ``reference`` says otherwise.
        frames, warmup, method, reference, defines, fullscreen, clear, supersample, accumulate, on_case:
            As for :func:`run_bench`.
        on_start: Called with the number of (variant, scene) cases once they are known.
        watchdog: As for :func:`run_bench` (``bench --timeout``).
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
    kind = "sweep" if sweep else "ablation" if ablate else "profiles"
    if kind == "profiles":
        chosen_profiles: list[str | None] = list(profiles)
        if not chosen_profiles:
            found = pack_profiles(pack, diags)
            if found is None:
                return BenchOutcome(None, diags, BenchFailure.PACK_ERRORS)
            chosen_profiles = found
        chosen = profile_variants(chosen_profiles)
    else:
        base = profiles[0] if profiles else None
        chosen = sweep_variants(base, *sweep) if sweep else ablation_variants(base, list(ablate))
        if kind == "ablation" and reference is None:
            reference = chosen[0].label
    labels = [v.label for v in chosen]
    if reference is not None and reference != "converged" and reference not in labels:
        diags.emit("EP521", None, f"Reference `{reference}` is not among the measured variants ({', '.join(labels)})",
                   help="Measure it too (`--profile " + reference + "`), or use `--reference converged`")
        return BenchOutcome(None, diags, BenchFailure.NO_REFERENCE)
    if on_start is not None:
        on_start((len(chosen) + (reference == "converged")) * len(scenes))

    def failed(profile, exc) -> None:
        for d in error_diagnostics(exc):
            diags.emit(d.code, d.span, f"Profile `{profile_label(profile)}`: {d.message}", help=d.help, notes=d.notes)

    try:
        result = run_bench(pack, chosen, scenes, size or DEFAULT_SIZE, diags, frames=frames, warmup=warmup,
                           method=method, reference=reference, defines=defines, fullscreen=fullscreen,
                           clear=clear, supersample=supersample, accumulate=accumulate, kind=kind,
                           on_case=on_case, on_error=failed, watchdog=watchdog)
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


def bench_limited(timeout: float, on_case=None, on_start=None, **kwargs) -> BenchOutcome:
    """:func:`bench_pack` (``kwargs``) in a child process, each GL step (a compile, a pass) within
    ``timeout`` seconds; past it the child is ended and the outcome is a
    :attr:`BenchFailure.TIMEOUT` with EP448 naming the pass (:mod:`enigma_pack.app.glworker`)."""
    def message(kind, *args) -> None:
        if kind == "case" and on_case is not None:
            on_case(*args)
        elif kind == "start" and on_start is not None:
            on_start(*args)

    outcome = call_limited(_bench_child, (kwargs,), timeout, message)
    if outcome[0] == "result":
        return outcome[1]
    diags = Diagnostics()
    if outcome[0] == "timeout":
        stopped_diagnostic(diags, outcome[2], outcome[1], timeout, what="the bench run")
        return BenchOutcome(None, diags, BenchFailure.TIMEOUT)
    died_diagnostic(diags, outcome[2], outcome[1], outcome[3])
    return BenchOutcome(None, diags, BenchFailure.PIPELINE)


def _bench_child(kwargs: dict, watch, send) -> BenchOutcome:
    return bench_pack(**kwargs, on_case=lambda profile, scene: send("case", profile, scene),
                      on_start=lambda n: send("start", n), watchdog=watch)


def write_outputs(result: BenchResult, plot: Path, images_dir: Path | None, json_out: Path | None,
                  diags: Diagnostics) -> list[Path] | None:
    """Write the trade-off plot (and, for a sweep, its curve beside it as ``<plot>.sweep.png``), the
    renders with their FLIP error maps against the reference and the contact sheet (``images_dir``),
    and the JSON; the files written, or None after an EP522 diagnostic."""
    written = []
    try:
        written.append(tradeoff_plot(result, plot))
        if result.kind == "sweep":
            written.append(sweep_plot(result, plot.with_name(plot.stem + ".sweep.png")))
        if images_dir is not None:
            for case in result.cases:
                folder = images_dir / profile_label(case.profile)
                write_png(case.image, folder / f"{case.scene}.png")
                reference = result.case(result.reference, case.scene).image
                write_png(flip_heat_map(flip_map(reference, case.image)), folder / f"{case.scene}.flip.png")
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
