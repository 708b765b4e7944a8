"""The render service: a pack (or a built manifest), a scene and debug options turn into one frame — the
image, the runtime's diagnostics, per-pass timings, target dumps, culling statistics, the inputs the
preview does not model — or the reason there is none (:class:`RenderFailure`).

Nothing here prints or ends the process; ``enigma-pack render``, ``watch``, ``check`` and ``bench`` use
it. Every failure a user can cause (a missing scene, a broken pack, a shader the driver rejects, no GL
driver, an unwritable output) is a coded diagnostic; anything else stays an exception. moderngl loads
only when a frame is rendered (:func:`render_frame`).
"""

from __future__ import annotations

import dataclasses
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from enigma_runtime.capture import write_png
from enigma_runtime.context import QUICK_WORK, ContextError, create_context
from enigma_runtime.inputs import ProgramInputs, unmodelled_inputs
from enigma_runtime.scene import Scene, SceneError
from enigma_runtime.scene import load_scene as _runtime_load_scene
from enigma_runtime.uniforms import FRAME_TIME

from ..build import build_pack
from ..core.diagnostics import Diagnostic, Diagnostics, Span
from ..core.manifest import load
from ..resolve.selection import Selection

if TYPE_CHECKING:
    from enigma_runtime.debug import NonFinite
    from enigma_runtime.regions import CullStats
    from rich.table import Table

__all__ = [
    "DEFAULT_SIZE",
    "DebugOptions",
    "RenderFailure",
    "RenderResult",
    "error_diagnostics",
    "load_scene",
    "open_context",
    "pass_hook",
    "pass_named",
    "presented",
    "quick_work",
    "render_frame",
    "render_manifest",
    "render_pack",
    "save_png",
    "warm_up",
]

#: Image size when neither the request nor the scene sets one.
DEFAULT_SIZE = (320, 180)
#: Auto warm-up stops once the mean colour of the image moves by at most this (0..255) twice in a row…
WARMUP_SETTLED = 0.25
#: … or after this many frames in all, of which the frames at the game's rate (the second run of
#: :func:`warm_up`) may take up to ``WARMUP_FINISH_MAX``.
WARMUP_MAX = 48
WARMUP_FINISH_MAX = 16
#: The ``frameTime`` of a warm-up frame, seconds (15 game frames): what a pack smooths over time
#: (auto-exposure as ``mix(target, previous, exp(-rate · frameTime))``, Iris's smoothed uniforms)
#: settles in a few frames instead of hundreds; what accumulates per frame (temporal anti-aliasing,
#: reprojected clouds) then settles in frames of 1/60 s. The frame shown is an ordinary 1/60 s frame.
WARMUP_FRAME_TIME = 0.25

NO_GL_HELP = "Install `libegl1` and `libgl1-mesa-dri`"


class RenderFailure(Enum):
    """Why a render produced no image; the value is the reason in words."""

    NO_SCENE = "no scene"
    NO_CULL_CAMERA = "no culling camera"
    BUILD = "the pack has errors"
    NO_GL = "no OpenGL"
    PIPELINE = "the pipeline did not run"
    TIMEOUT = "a pass ran past the time limit"


@dataclass(frozen=True, slots=True)
class DebugOptions:
    """How to render: frame count and the debugging aids of ``enigma-pack render``.

    Attributes:
        frames: Frames to render; the image is the last one.
        timings: Measure GPU time per pass (a warm-up frame, then the median of ``frames``).
        dump_dir: Write every target after every pass of the last frame here (and a contact sheet).
        check_finite: Stop at the first pass and float target holding NaN or Inf (EP444).
        regions: Draw the terrain culling boxes over the image.
        cull_camera: Cull terrain with the scene's ``cull_camera`` instead of its camera.
        inputs: List, per program, the uniforms, samplers and attributes the runtime supplies only
            as a stand-in (:mod:`enigma_runtime.inputs`).
        warmup: Frames rendered first and thrown away; ``None`` (auto): none for a pack without
            state across frames, else until the image settles (:data:`WARMUP_SETTLED`, at most
            :data:`WARMUP_MAX`) — auto-exposure and temporal filters start from empty history.
        progress: Called as ``progress(what, done, total)`` while the render goes (building,
            compiling, then pass by pass; ``total`` 0 while unknown): a progress bar's feed.
        watch: Called as ``watch(pass id, program)`` before the compile (``"<compile>"``) and
            before every pass, each pass finished on the GPU before the next is named: the time
            limit's feed (:mod:`enigma_pack.app.glworker`).
    """

    frames: int = 1
    timings: bool = False
    dump_dir: Path | None = None
    check_finite: bool = False
    regions: bool = False
    cull_camera: bool = False
    inputs: bool = False
    warmup: int | None = None
    progress: Callable[[str, int, int], None] | None = None
    watch: Callable[[str, str | None], None] | None = None


@dataclass
class RenderResult:
    """One render: the image, or the failure and its diagnostics.

    Attributes:
        image: The last frame, ``(H, W, 4)`` uint8 (None on failure).
        diagnostics: Scene diagnostics (before the build) or the runtime's (after it), in the order
            they were found.
        failure: Why there is no image (None when there is one).
        scene: The scene rendered.
        size: ``(width, height)`` rendered.
        build_diagnostics: The build's diagnostics, sorted (None when nothing was built here).
        error: The runtime exception behind :attr:`RenderFailure.PIPELINE`.
        error_diagnostics: Its diagnostics (every failing program, each at its pack line).
        program_failed: The error is a program that does not compile or link (not a draw-time error).
        nonfinite: What ``check_finite`` found (None when every value was finite or nothing checked).
        timings: Per-pass GPU times as a table (``DebugOptions.timings``).
        cull_stats: Terrain culling statistics (``DebugOptions.regions``).
        dumps: ``(image count, contact sheet)`` of every target dump written.
        inputs: The programs' unmodelled inputs (``DebugOptions.inputs``; only programs with any).
        counters: What the last frame ran, skipped, drew, culled and allocated, with the shadow
            map's coverage (``enigma_runtime.counters.frame_counters``; with ``DebugOptions.timings``).
    """

    image: np.ndarray | None = None
    diagnostics: Diagnostics = field(default_factory=Diagnostics)
    failure: RenderFailure | None = None
    scene: Scene | None = None
    size: tuple[int, int] | None = None
    build_diagnostics: list[Diagnostic] | None = None
    error: Exception | None = None
    error_diagnostics: list[Diagnostic] = field(default_factory=list)
    program_failed: bool = False
    nonfinite: NonFinite | None = None
    counters: dict | None = None
    timings: Table | None = None
    cull_stats: CullStats | None = None
    dumps: list[tuple[int, Path]] = field(default_factory=list)
    warmup_frames: int = 0
    warmup_seconds: float = 0.0  # the game time those frames lasted
    inputs: list[ProgramInputs] | None = None

    @property
    def ok(self) -> bool:
        return self.failure is None


def load_scene(spec: str | None, diags: Diagnostics) -> Scene | None:
    """The built-in scene or scene file ``spec`` (None: the default scene); EP439 when it cannot be loaded."""
    try:
        return _runtime_load_scene(spec)
    except (SceneError, OSError, ValueError) as exc:
        # Not a file of the pack: the message names the scene (and its file and line, when it has one).
        diags.emit("EP439", None, f"Scene `{spec or 'default'}` cannot be loaded: {exc}")
    return None


def presented(image: np.ndarray) -> np.ndarray:
    """The frame as the game's window shows it: opaque. The window has no alpha, so what ``final``
    writes there is never seen, and packs leave it at 0 (a PNG of that would be transparent)."""
    out = image.copy()
    out[..., 3] = 255
    return out


def error_diagnostics(exc) -> list[Diagnostic]:
    """Diagnostics of a runtime failure (every failing program, each through the one log path)."""
    out = []
    for one in [exc, *getattr(exc, "more", [])]:
        out.extend(one.diagnostics())
    return out


def open_context(diags: Diagnostics, quick: bool = False):
    """A headless OpenGL context, or None after an EP430 diagnostic (``quick``: see
    :func:`enigma_runtime.context.create_context`)."""
    try:
        return create_context(quick=quick)
    except ContextError as exc:
        diags.emit("EP430", None, str(exc), help=NO_GL_HELP)
        return None


def warm_up(pipe, scene: Scene, frames: int | None, frame_time: float = WARMUP_FRAME_TIME,
            finish: bool = True) -> int:
    """Render and discard frames before the one shown; returns how many.

    ``frames=None`` decides from the pack: a pack that reads a target before writing it and never
    clears it (:meth:`enigma_runtime.pipeline.Pipeline.history_targets`) gets frames until its
    mean colour settles, any other pack none (its first frame is its steady state, so it costs
    nothing). They come in two runs: frames of ``frame_time`` of game time
    (:data:`WARMUP_FRAME_TIME`) until the image settles — what the pack smooths over time, such
    as auto-exposure — then, with ``finish``, frames of 1/60 s until it settles again — what
    accumulates per frame (temporal anti-aliasing, reprojected clouds) at the game's own rate, as
    it would hold after long frames that moved every animation 15× as far; at most
    :data:`WARMUP_MAX` frames in all. ``frames=N`` renders N: the first two thirds of
    ``frame_time``, the rest (with ``finish``) of 1/60 s.
    """
    if frames is not None:
        frames = max(0, frames)
        long = frames - frames // 3 if finish else frames
        for i in range(frames):
            pipe.render(scene, read="none", frame_time=frame_time if i < long else FRAME_TIME)
        return frames
    if not pipe.history_targets():
        return 0
    finishing = finish and frame_time != FRAME_TIME  # a second run only after long frames
    count = _settle(pipe, scene, frame_time, WARMUP_MAX - (WARMUP_FINISH_MAX if finishing else 0))
    if finishing:
        count += _settle(pipe, scene, FRAME_TIME, WARMUP_MAX - count)
    return count


def _settle(pipe, scene: Scene, frame_time: float, limit: int) -> int:
    """Frames of ``frame_time`` until the mean colour moves by at most :data:`WARMUP_SETTLED` twice
    in a row (at most ``limit``); returns how many."""
    # Settled is judged on the mean colour, not per pixel: temporal anti-aliasing jitters every
    # pixel from frame to frame for good, while what warms up (exposure, accumulation) moves the
    # whole image.
    if limit <= 0:
        return 0
    previous = _mean_rgb(pipe.render(scene, frame_time=frame_time))
    count, calm = 1, 0
    while count < limit and calm < 2:
        mean = _mean_rgb(pipe.render(scene, frame_time=frame_time))
        count += 1
        calm = calm + 1 if float(np.abs(mean - previous).max()) <= WARMUP_SETTLED else 0
        previous = mean
    return count


def _mean_rgb(image: np.ndarray) -> np.ndarray:
    return image[..., :3].reshape(-1, 3).mean(axis=0)


def render_frame(manifest: dict, root: Path, ctx, scene: Scene, size: tuple[int, int],
                 options: DebugOptions = DebugOptions(), fullscreen: str = "auto", ahead=None) -> RenderResult:
    """Render ``scene`` with a fresh pipeline of the built ``manifest`` (at ``root``) on ``ctx``
    (``ahead``: helpers compiling its passes, :class:`enigma_runtime.precompile.CompileAhead`)."""
    # reason: enigma_runtime.pipeline and .debug load moderngl; commands that never render must not.
    from enigma_runtime import counters, debug, pipeline

    result = RenderResult(scene=scene, size=tuple(size))
    diags = result.diagnostics
    checker = debug.FiniteChecker() if options.check_finite else None
    dumpers = [debug.TargetDumper(options.dump_dir)] if options.dump_dir is not None else []
    pipe = None
    progress = options.progress
    watch = options.watch
    try:
        if progress is not None:
            progress(f"compiling {len(manifest.get('programs') or {})} programs", 0, 0)
        if watch is not None:
            watch("<compile>", None)
        pipe = pipeline.Pipeline.from_manifest(manifest, root, ctx, tuple(size), diagnostics=diags,
                                               fullscreen=fullscreen)
        pipe.pass_hook = pass_hook(pipe, ctx, progress, watch)
        if ahead is not None:
            pipe.pre_pass_hook = ahead.before_pass
        if watch is not None and pipe.passes:
            watch(*pass_named(pipe.passes, 0))
        if options.cull_camera:
            pipe.cull_camera = scene.cull_camera
        result.warmup_frames = warm_up(pipe, scene, options.warmup)
        result.warmup_seconds = float(pipe.state.elapsed)
        image = debug.render_frames(pipe, scene, options.frames, timings=options.timings,
                                    observers=[checker] if checker is not None else [],
                                    last_frame_observers=dumpers)
        if options.timings:
            result.timings = debug.timings_table(pipe, pipe.last_timings or {}, options.frames)
            result.counters = counters.frame_counters(pipe, shadow_coverage=True)
        if options.regions:
            image = debug.region_overlay(pipe, image)
            result.cull_stats = pipe.cull_stats()
        if options.inputs:
            result.inputs = unmodelled_inputs(pipe)
    except pipeline.PipelineError as exc:
        result.failure, result.error = RenderFailure.PIPELINE, exc
        result.error_diagnostics = error_diagnostics(exc)
        result.program_failed = isinstance(exc, pipeline.ProgramError)
        for d in result.error_diagnostics:
            diags.emit(d.code, d.span, d.message, help=d.help, notes=d.notes)
        return result
    finally:
        if pipe is not None:
            pipe.release()
    result.image = presented(image)
    result.nonfinite = checker.finding if checker is not None else None
    result.dumps = [(len(d.images), d.sheet) for d in dumpers if d.sheet is not None]
    return result


def pass_named(passes: list, index: int) -> tuple[str, str | None]:
    """(pass id, program) of pass ``index`` of a frame (wrapping: after the last, the first)."""
    spec = passes[index % len(passes)]
    return str(spec.get("id", index)), spec.get("program")


def pass_hook(pipe, ctx, progress=None, watch=None):
    """The pipeline's after-pass hook for ``progress`` and ``watch`` (None when neither is set).

    With ``watch``, each pass is finished on the GPU before the next is named to it, so the pass
    a time limit names is the one the GPU is in (the caller names the first one when it starts).
    """
    if progress is None and watch is None:
        return None
    passes = pipe.passes
    count = [0]

    def hook(index: int, spec: dict) -> None:
        count[0] += 1
        if progress is not None:
            n = len(passes)
            progress(f"frame {count[0] // max(n, 1) + 1} · {spec.get('id', index)}", count[0] % n or n, n)
        if watch is not None:
            ctx.finish()  # the pass named next is the one the GPU is in until the next call
            watch(*pass_named(passes, index + 1))

    return hook


def quick_work(size: tuple[int, int], debug: DebugOptions) -> bool:
    """Whether a render is small enough for a quick context (:data:`QUICK_WORK`)."""
    frames = max(1, debug.frames) + (debug.warmup if isinstance(debug.warmup, int) else 0)
    return size[0] * size[1] * frames <= QUICK_WORK


def render_manifest(root: Path, scene: Scene, size: tuple[int, int], debug: DebugOptions = DebugOptions(),
                    fullscreen: str = "auto") -> RenderResult:
    """Render the manifest built at ``root`` on a context of its own (a quick one for a small
    preview: see :func:`enigma_runtime.context.create_context`). Under a time limit:
    :func:`enigma_pack.app.glworker.render_manifest_limited`."""
    # reason: the helpers' module is needed only once a context exists.
    from enigma_runtime.precompile import CompileAhead

    diags = Diagnostics()
    quick = quick_work(size, debug)
    ctx = open_context(diags, quick=quick)
    if ctx is None:
        return RenderResult(diagnostics=diags, failure=RenderFailure.NO_GL, scene=scene, size=tuple(size))
    manifest = load(root)
    ahead = CompileAhead.start(ctx, root, manifest, size, quick=quick, fullscreen=fullscreen)
    result = None
    try:
        result = render_frame(manifest, root, ctx, scene, size, debug, fullscreen, ahead=ahead)
        return result
    finally:
        if ahead is not None:
            ahead.stop(completed=result is not None and result.failure is None)
        ctx.release()


def render_pack(pack: Path, scene_spec: str | None = None, *, size: tuple[int, int] | None = None,
                selection: Selection | None = None, ticks: int | None = None,
                debug: DebugOptions = DebugOptions(), fullscreen: str = "auto",
                render: Callable[..., RenderResult] | None = None) -> RenderResult:
    """Build ``pack`` into a temporary folder and render one frame of a scene.

    Args:
        pack: Pack folder or .zip.
        scene_spec: Built-in scene name or scene YAML file (None: the default scene).
        size: Image size (None: the scene's, else :data:`DEFAULT_SIZE`).
        selection: Profile and options to build with.
        ticks: Time of day in ticks, replacing the scene's.
        debug: Frames and debugging aids.
        fullscreen: How eligible fullscreen passes run (``auto``, ``fragment``, ``compute``).
        render: Renders the built manifest, called as :func:`render_manifest` is (the default);
            ``render --timeout`` passes :func:`enigma_pack.app.glworker.render_manifest_limited`.
    """
    diags = Diagnostics()
    scene = load_scene(scene_spec, diags)
    if scene is None:
        return RenderResult(diagnostics=diags, failure=RenderFailure.NO_SCENE)
    if ticks is not None:
        scene = dataclasses.replace(scene, time_ticks=int(ticks))
    if debug.cull_camera and scene.cull_camera is None:
        diags.emit("EP447", Span(str(scene_spec), 1, 1) if scene_spec else None,
                   f"Scene `{scene.name or 'default'}` has no `cull_camera` for `--cull-camera`",
                   help="Add a `cull_camera:` mapping with the fields of `camera:` to the scene file")
        return RenderResult(diagnostics=diags, failure=RenderFailure.NO_CULL_CAMERA, scene=scene)
    width, height = size or tuple(scene.size or DEFAULT_SIZE)
    selection = scene_selection(selection or Selection(), scene)
    if debug.progress is not None:
        debug.progress("building", 0, 0)
    with tempfile.TemporaryDirectory(prefix="enigma-render-") as tmp:
        built = build_pack(pack, Path(tmp) / "build", selection)
        if not built.ok:
            return RenderResult(failure=RenderFailure.BUILD, scene=scene, size=(width, height),
                                build_diagnostics=built.diagnostics)
        result = (render or render_manifest)(Path(tmp) / "build", scene, (width, height), debug, fullscreen)
    result.build_diagnostics = built.diagnostics
    return result


def scene_selection(selection: Selection, scene: Scene) -> Selection:
    """``selection`` with the scene's ``options:`` under its own defines (``-D`` wins)."""
    if not scene.options:
        return selection
    return dataclasses.replace(selection, defines={**dict(scene.options), **selection.defines})


def save_png(image: np.ndarray, out: Path, diags: Diagnostics) -> bool:
    """Write ``image`` to ``out`` atomically; False after an EP443 diagnostic."""
    try:
        write_png(image, out)
    except OSError as exc:
        diags.emit("EP443", Span(str(out), 1, 1), f"Cannot write `{out}`: {exc.strerror or exc}")
        return False
    return True
