"""Turn a built manifest (``manifest.json``, ``programs/``, ``assets/``) into GPU programs and run frames.

:meth:`Pipeline.from_manifest` compiles every program of the manifest (:mod:`enigma_runtime.programs`)
and plans which fullscreen passes run as compute (:mod:`enigma_runtime.lowering`);
:meth:`Pipeline.render` runs one frame over a scene and returns the final image. The pipeline
composes the parts that do the work:

* :class:`~enigma_runtime.targets.RenderTargets`: the render targets, made on first use;
* :class:`~enigma_runtime.resources.Resources`: atlas, lightmap, custom textures and images,
  storage buffers;
* :class:`~enigma_runtime.binding.Binder`: sampler and image units for each pass;
* :mod:`enigma_runtime.passes`: one runner per pass kind (clear, copy, geometry, fullscreen,
  compute), run in manifest order;
* :class:`~enigma_runtime.uploads.SceneMeshes`: the scene's meshes on the GPU, uploaded once per scene;
* :class:`~enigma_runtime.state_cache.StateCache` and :class:`~enigma_runtime.mipmaps.MipmapGenerator`.

:class:`PipelineError`, :class:`ProgramError` and :class:`RenderError` are defined in
:mod:`enigma_runtime.programs` and importable from here.
"""

from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np

from enigma_pack.core.diagnostics import Diagnostics, Span

from .binding import Binder, history_targets
from .capture import read_rgba8, read_texture
from .clears import ClearPlan, plan_clears
from .context import IndexedGL
from .counters import FrameCounters
from .lowering import FULLSCREEN_MODES, FullscreenLowering, LoweringEntry
from .mesh import build_scene_meshes
from .meshcache import eye_environment, scene_meshes
from .mipmaps import MipmapGenerator
from .passes import RUNNERS, FrameProgress, OutputImage, present_colortex0
from .programs import CompiledProgram, PipelineError, ProgramError, RenderError, compile_program
from .regions import CullStats, cull_stats
from .resources import Resources
from .state_cache import StateCache
from .targets import RenderTargets, clear_method_for, target_specs
from .timing import PassTimer, timing_method_for
from .uniforms import FRAME_TIME, FrameState, frame_uniforms
from .uploads import SceneMeshes
from .world import WorldSettings, generate_world

__all__ = [
    "PendingImage",
    "Pipeline",
    "PipelineError",
    "ProgramError",
    "RenderError",
    "material_lookup",
]


#: Values of ``Pipeline.render(..., read=...)``.
READ_MODES = ("sync", "none", "async")


class PendingImage:
    """A final image on its way back from the GPU (``Pipeline.render(..., read="async")``).

    The read goes into its own pixel buffer object, so later frames do not overwrite it;
    :meth:`result` waits for it and frees the buffer.
    """

    def __init__(self, ctx, output) -> None:
        output.ensure()
        self.size = output.size
        w, h = self.size
        self._buffer = ctx.buffer(reserve=w * h * 4)
        output.framebuffer.read_into(self._buffer, components=4, alignment=1)
        self._image: np.ndarray | None = None

    def result(self) -> np.ndarray:
        """The image, ``(H, W, 4)`` uint8 RGBA, top row first (blocks until the GPU is done)."""
        if self._image is None:
            w, h = self.size
            data = np.frombuffer(self._buffer.read(), dtype=np.uint8)
            self._image = data.reshape(h, w, 4)[::-1].copy()
            self._buffer.release()
        return self._image


def material_lookup(materials: dict):
    """``block_id(name, states) -> int`` from the manifest's material table (first claim wins)."""
    table: dict[str, list[tuple[dict, int]]] = {}
    for entry in (materials or {}).get("blocks", []):
        if entry.get("tag"):
            continue
        name = str(entry.get("block", ""))
        if ":" not in name:
            name = "minecraft:" + name
        table.setdefault(name, []).append((dict(entry.get("states") or {}), int(entry.get("id", -1))))

    def block_id(name: str, states=None) -> int:
        key = name if ":" in name else "minecraft:" + name
        have = dict(states or {})
        for want, value in table.get(key, ()):
            if all(str(have.get(k)) == str(v) for k, v in want.items()):
                return value
        return -1

    return block_id


def _eye_environment(scene) -> dict | None:
    """``isEyeInWater`` and ``eyeBrightness`` from the block around the camera in the scene's world
    (kept with the scene's meshes: :func:`enigma_runtime.meshcache.eye_environment`)."""
    settings = getattr(scene, "world", None)
    position = getattr(getattr(scene, "camera", None), "position", None)
    if settings is None or position is None:
        return None
    if not isinstance(settings, WorldSettings):
        return None
    return eye_environment(scene, lambda: _eye_block(settings, position))


def _eye_block(settings: WorldSettings, position) -> dict:
    world = generate_world(settings)
    name = world.block_at(position).name
    block, sky = world.light_at(position)
    medium = {"minecraft:water": 1, "minecraft:lava": 2, "minecraft:powder_snow": 3}.get(name, 0)
    return {"isEyeInWater": medium, "eyeBrightness": (block * 16, sky * 16)}


class Pipeline:
    """A manifest ready to render: programs compiled, passes prepared, targets created on demand.

    Use :meth:`from_manifest`; then :meth:`render` once per frame.

    Attributes:
        manifest: The manifest data.
        root: The manifest's folder (``programs/`` and ``assets/`` are read from there).
        size: Output size in pixels.
        diagnostics: Warnings collected while preparing and rendering (EP433-EP447).
        programs: Program key -> :class:`~enigma_runtime.programs.CompiledProgram`.
        targets: The render targets (:class:`enigma_runtime.targets.RenderTargets`).
        resources: Atlas, generated and custom textures, images and buffers
            (:class:`enigma_runtime.resources.Resources`).
        binder: Binds each pass's samplers and images (:class:`enigma_runtime.binding.Binder`).
        output: The RGBA8 image a frame ends in (:class:`enigma_runtime.passes.OutputImage`).
        progress: What the passes of the current frame did (:class:`enigma_runtime.passes.FrameProgress`).
        frame: The uniform values of the frame being (or last) rendered; None before the first.
        scene_meshes: The last scene's meshes on the GPU (:class:`enigma_runtime.uploads.SceneMeshes`).
        state_cache: Per-draw GL state and vertex arrays (:class:`enigma_runtime.state_cache.StateCache`);
            ``state_cache.stats()`` counts hits and misses.
        observers: Called after every pass (``after_pass(pipeline, index, spec)``) and at the end
            of each frame (``after_frame(pipeline)``); see :mod:`enigma_runtime.debug`.
        last_timings: Pass id -> GPU milliseconds of the last ``render(..., timings=True)``.
        timing_method: ``"auto"`` (default), ``"query"`` or ``"sync"``: how those are measured
            (:class:`enigma_runtime.timing.PassTimer`).
        cull_camera: A camera that culls terrain regions instead of the scene camera (debugging).
        clear_plan: The per-frame clears skipped (:class:`enigma_runtime.clears.ClearPlan`); every
            target is cleared while observers are attached.
        counters: What the last frame ran, skipped, drew and culled
            (:class:`enigma_runtime.counters.FrameCounters`; ``frame_counters`` adds allocations).
    """

    def __init__(self, manifest: dict, root: Path, ctx, size: tuple[int, int], diagnostics: Diagnostics) -> None:
        self.manifest = manifest
        self.root = Path(root)
        self.ctx = ctx
        self.size = (max(1, int(size[0])), max(1, int(size[1])))
        self.diagnostics = diagnostics
        self.passes: list[dict] = list(manifest.get("passes") or [])
        self.programs: dict[str, CompiledProgram] = {}
        self.targets = RenderTargets(ctx, target_specs(ctx, manifest, self.size))
        self.state = FrameState()
        self.indexed = IndexedGL()
        self.block_id = material_lookup(manifest.get("materials") or {})
        self._warned: set = set()
        self.resources = Resources(ctx, manifest, self.root, self.size, self.warn_once)
        self.binder = Binder(self.targets, self.resources, self.passes)
        self.output = OutputImage(ctx, self.size)
        self.progress = FrameProgress()
        self.frame = None
        self.scene_meshes: SceneMeshes | None = None
        self.mipmaps = MipmapGenerator(ctx)
        self.lowering: FullscreenLowering | None = None
        self.clear_plan = ClearPlan()
        self.counters = FrameCounters()
        self.state_cache = StateCache(ctx)
        self.observers: list = []
        # Called as pass_hook(index, spec) after every pass: progress reporting only (unlike an
        # observer it reads nothing, so the frame keeps its skipped clears).
        self.pass_hook = None
        # Called as pre_pass_hook(index, spec) before every pass: the compile-ahead helper
        # (enigma_runtime.precompile) waits there for a pass a helper process is compiling.
        self.pre_pass_hook = None
        # The pass a rehearsal (:meth:`rehearse`) draws; None while rendering frames.
        self._rehearsal: int | None = None
        self._probe: SceneMeshes | None = None  # a rehearsal's meshes (never the scene's)
        self._eye: tuple | None = None  # (scene, its isEyeInWater/eyeBrightness values)
        self.last_timings: dict[str, float] | None = None
        # Program key -> stages rewritten from the compatibility profile (enigma_pack.core.glsl.compat).
        self.compat_programs: dict[str, list[str]] = {}
        # How `render(timings=True)` measures: "query" (GL timer queries), "sync" (finish + wall
        # time per pass) or "auto" (sync on a CPU rasteriser, where queries mislead).
        self.timing_method = "auto"
        self.cull_camera = None
        self._timer: PassTimer | None = None
        self._report_formats()

    # -- construction -----------------------------------------------------------------------

    @classmethod
    def from_manifest(cls, manifest: dict, root, ctx, size: tuple[int, int], diagnostics: Diagnostics | None = None,
                      fullscreen: str = "auto", skip_clears: bool = True, clear: str = "auto") -> "Pipeline":
        """Compile every program of ``manifest`` and prepare its passes.

        Args:
            manifest: Manifest data (``enigma_pack.manifest.build.load``).
            root: The folder holding ``manifest.json``.
            ctx: A moderngl context of OpenGL 4.3 or newer (:func:`enigma_runtime.context.create_context`).
            size: Output (screen) size in pixels.
            diagnostics: Collector for warnings; a new one when omitted.
            fullscreen: ``compute`` runs every fullscreen pass it can as a compute dispatch
                (:mod:`enigma_runtime.lowering`), ``fragment`` none, ``auto`` compute on NVIDIA
                only; :meth:`lowering_report` says which ran how.
            skip_clears: Skip the per-frame clear of targets every pixel of which a pass writes
                before anything reads them (:mod:`enigma_runtime.clears`; the pixels are the same).
            clear: How the remaining clears are issued: ``framebuffer`` (``glClear``), ``teximage``
                (``glClearTexImage``) or ``auto`` (per driver: ``enigma_runtime.targets.clear_method_for``).

        Raises:
            ValueError: ``fullscreen`` is not ``auto``, ``fragment`` or ``compute``.
            ProgramError: A program fails to compile or link; it carries the driver log, and
                ``more`` holds the other failing programs.
        """
        if fullscreen not in FULLSCREEN_MODES:
            raise ValueError(f"fullscreen must be one of {', '.join(FULLSCREEN_MODES)}, not {fullscreen!r}")
        method = clear_method_for(ctx, clear)
        pipe = cls(manifest, Path(root), ctx, size, diagnostics if diagnostics is not None else Diagnostics())
        pipe.targets.clear_method = method
        try:
            pipe._compile_all()
            pipe.lowering = FullscreenLowering.plan(pipe, fullscreen)
            pipe.clear_plan = plan_clears(pipe) if skip_clears else ClearPlan()
        except PipelineError:
            pipe.release()
            raise
        return pipe

    def _report_formats(self) -> None:
        for name, spec in self.targets.specs.items():
            if spec.layout.padded:
                asked = spec.layout.requested or spec.layout.name
                self.diagnostics.emit(
                    "EP433",
                    None,
                    f"Target `{name}` format `{asked}` cannot be rendered to here; stored as "
                    f"{spec.layout.components} channels of `{spec.layout.dtype}`",
                    help="Use a colour-renderable format such as `RGBA16F`",
                )

    def _compile_all(self) -> None:
        # Compile everything before failing, so one run reports every broken program.
        failures: list[ProgramError] = []
        for key, record in sorted((self.manifest.get("programs") or {}).items()):
            try:
                program, rewritten = compile_program(self.ctx, self.root, key, record)
            except ProgramError as exc:
                failures.append(exc)
                continue
            self.programs[key] = program
            if rewritten:
                self.compat_programs[key] = rewritten
        if failures:
            first = failures[0]
            first.more = failures[1:]
            raise first

    # -- public API --------------------------------------------------------------------------

    def allocated_textures(self) -> dict[str, object]:
        """Render-target textures created so far (``colortex0.main``, ``colortex0.alt``, ``depthtex0``)."""
        return self.targets.allocated()

    def lowering_report(self) -> list[LoweringEntry]:
        """How each fullscreen pass runs (``compute`` or ``fragment``) and why a pass was not lowered."""
        return list(self.lowering.entries) if self.lowering is not None else []

    def read_target(self, name: str, side: str = "main") -> np.ndarray:
        """The current contents of a target side as float32 ``(H, W, C)``, top row first."""
        return read_texture(self.targets.texture(name, side))

    def render(self, scene, meshes: dict | None = None, atlas: np.ndarray | None = None,
               timings: bool = False, read: str = "sync", frame_time: float | None = None):
        """Render one frame of ``scene`` and return the final image.

        Args:
            scene: A scene (``enigma_runtime.scene.Scene`` or anything with ``camera``,
                ``time_ticks``, ``rain``).
            meshes: Geometry name -> mesh; built with ``enigma_runtime.mesh.build_scene_meshes``
                (with this manifest's block IDs) when omitted, and cached per scene.
            atlas: ``(H, W, 4)`` uint8 block atlas; ``enigma_runtime.atlas.block_atlas()`` when omitted.
            timings: Wrap every pass in a GL timer query; :attr:`last_timings` then maps pass id
                to GPU milliseconds for this frame (``enigma_runtime.timing.render_frames`` takes
                the median over frames).
            read: ``"sync"`` reads the final image back and returns it; ``"none"`` reads nothing
                (warm-up and measured frames: :meth:`read_output` reads the last one later);
                ``"async"`` starts the read into a pixel buffer object and returns a
                :class:`PendingImage` at once, without waiting for the GPU.
            frame_time: The frame's ``frameTime`` in seconds (1/60 when omitted); the game time the
                frame advances ``frameTimeCounter`` and every smoothed value by. Warm-up frames
                pass a longer one, so what a pack smooths over time settles in fewer frames.

        Returns:
            ``(H, W, 4)`` uint8 RGBA, top row first; None for ``read="none"``; a
            :class:`PendingImage` for ``read="async"``.

        Raises:
            RenderError: The driver rejected a pass.
        """
        if read not in READ_MODES:
            raise ValueError(f"read must be one of {', '.join(READ_MODES)}, not {read!r}")
        gpu = self._scene_meshes(scene, meshes)
        if self._eye is None or self._eye[0] is not scene:
            self._eye = (scene, _eye_environment(scene))
        self.counters = FrameCounters()
        frame = self._begin_frame(scene, atlas, FRAME_TIME if frame_time is None else float(frame_time), self._eye[1])
        self._report_custom_errors()
        timer = self._pass_timer() if timings else None
        for index, spec in enumerate(self.passes):
            runner = RUNNERS.get(spec.get("kind", ""))
            if runner is None:
                continue
            if self.pre_pass_hook is not None:
                self.pre_pass_hook(index, spec)
            try:
                if timer is not None:
                    with timer.measure(index):
                        skipped = runner(self, index, spec, frame, gpu)
                else:
                    skipped = runner(self, index, spec, frame, gpu)
            except moderngl.Error as exc:
                raise RenderError(f"Pass `{spec.get('id')}` failed on the driver: {exc}") from None
            if skipped:
                self.counters.passes_skipped[str(spec.get("id", index))] = skipped
            else:
                self.counters.passes_run.append(str(spec.get("id", index)))
            for observer in self.observers:
                observer.after_pass(self, index, spec)
            if self.pass_hook is not None:
                self.pass_hook(index, spec)
        if not self.progress.final_done:
            present_colortex0(self)
        for observer in self.observers:
            observer.after_frame(self)
        self.targets.reset_filters()
        self.mipmaps.reset_filters()
        if read == "async":
            pending = PendingImage(self.ctx, self.output)
        else:
            self.ctx.finish()
        if timer is not None:
            self.last_timings = timer.collect(self.passes)
            if not timer.available:
                self.warn_once(("timer",), "EP446", None,
                               "This driver offers no GL timer queries; pass timings are empty")
        self.state.frame += 1
        self.state.elapsed += self.state.frame_time
        if read == "async":
            return pending
        if read == "none":
            return None
        return read_rgba8(self.output.ensure())

    def draw_mode(self, index: int) -> str:
        """How pass ``index`` does its GPU work: ``"full"`` while rendering frames; in a
        :meth:`rehearse`, ``"probe"`` for the rehearsed pass (its draw or dispatch, into one pixel
        or one work group) and ``"none"`` for the passes before it (state, bindings, uniforms and
        mip chains as the frame sets them; no draw, dispatch, clear or copy)."""
        if self._rehearsal is None:
            return "full"
        return "probe" if index == self._rehearsal else "none"

    def rehearse(self, scene, index: int, meshes: dict) -> None:
        """Make the driver compile pass ``index`` for the state the first frame draws it with.

        Drivers that compile a program's code at its first draw, for the GL state of that draw
        (llvmpipe), key the code by that state. A rehearsal runs the passes before ``index`` without
        their GPU work, so every piece of state they set (and leave set) is the frame's, then
        draws pass ``index`` into a one-pixel viewport (:meth:`draw_mode`): the driver compiles
        what the frame will need and, with its shader disk cache on, stores it for another
        process (:mod:`enigma_runtime.precompile`). Nothing is read back and the frame counter
        does not move.

        Args:
            scene: Any scene (uniform values do not change what is compiled).
            index: The pass to compile.
            meshes: Geometry name -> mesh; a few triangles each is enough
                (:func:`enigma_runtime.precompile.probe_meshes`). Uploaded once for every rehearsal
                with the same ``meshes``; the scene's own meshes stay as they were.
        """
        if self._probe is None or self._probe.meshes is not meshes:
            if self._probe is not None:
                self.state_cache.release_owned()
                self._probe.release()
            self._probe = SceneMeshes.upload(self.ctx, scene, meshes)
        gpu = self._probe.gpu
        # Fresh mipmapped targets: a mip chain an earlier rehearsal allocated changes how a later
        # one samples (the other targets are as the first frame finds them either way).
        self.targets.reset({name for spec in self.passes for name in spec.get("mipmaps") or ()})
        frame = self._begin_frame(scene, None, FRAME_TIME, None)
        self._rehearsal = int(index)
        try:
            for i, spec in enumerate(self.passes[: index + 1]):
                runner = RUNNERS.get(spec.get("kind", ""))
                if runner is not None:
                    try:
                        runner(self, i, spec, frame, gpu)
                    except moderngl.Error as exc:
                        raise RenderError(f"Pass `{spec.get('id')}` failed on the driver: {exc}") from None
        finally:
            self._rehearsal = None
            self.targets.reset_filters()
            self.mipmaps.reset_filters()
        self.ctx.finish()

    def read_output(self) -> np.ndarray:
        """The last frame's final image, ``(H, W, 4)`` uint8 RGBA, top row first (a synchronous read)."""
        return read_rgba8(self.output.ensure())

    def history_targets(self) -> list[str]:
        """Targets that carry state from one frame to the next
        (:func:`enigma_runtime.binding.history_targets`): a pack with any renders its steady state only
        after a few frames."""
        return history_targets(self.passes, self.manifest.get("targets") or {})

    def cull_stats(self) -> CullStats:
        """Terrain regions of the last frame kept and dropped by the culling camera.

        Returns:
            ``enigma_runtime.regions.CullStats`` (``visible``, ``culled``); the culling camera is
            :attr:`cull_camera` when set, else the scene camera.
        """
        return cull_stats(self)

    def warn_once(self, key, code: str, span: Span | None, message: str, help: str | None = None) -> None:
        """Emit a diagnostic the first time ``key`` is seen (later calls with the key do nothing)."""
        if key in self._warned:
            return
        self._warned.add(key)
        self.diagnostics.emit(code, span, message, help=help)

    def release(self) -> None:
        """Free every GPU object the pipeline created (the context stays)."""
        if self.lowering is not None:
            self.lowering.release()
        self.mipmaps.release()
        self.state_cache.release()
        if self._timer is not None:
            self._timer.release()
            self._timer = None
        self.targets.release()
        for cp in self.programs.values():
            cp.program.release()
        if self.scene_meshes is not None:
            self.scene_meshes.release()
        if self._probe is not None:
            self._probe.release()
            self._probe = None
        self.output.release()
        self.resources.release()
        self.programs.clear()
        self.scene_meshes = None

    # -- helpers -----------------------------------------------------------------------------

    def _begin_frame(self, scene, atlas, frame_time: float, eye: dict | None):
        """The frame's uniform values, with the atlas, fog colour, progress and per-frame
        resources set up for it (:meth:`render` and :meth:`rehearse`)."""
        self.resources.ensure_atlas(atlas, self.programs.values())
        self.state.frame_time = frame_time
        frame = frame_uniforms(scene, self.manifest, self.size, self.state, self.resources.atlas_size, eye)
        self.frame = frame
        self.targets.fog_color = tuple(frame.values["fogColor"])
        self.progress = FrameProgress()
        self.resources.start_frame(frame)
        return frame

    def _pass_timer(self) -> PassTimer:
        method = self.timing_method if self.timing_method != "auto" else timing_method_for(self.ctx)
        if self._timer is None or self._timer.method != method:
            if self._timer is not None:
                self._timer.release()
            self._timer = PassTimer(self.ctx, method)
        self._timer.start_frame()
        return self._timer

    def _report_custom_errors(self) -> None:
        cs = self.state.custom_state
        if cs is None:
            return
        spans = {r["name"]: r.get("span") for r in self.manifest.get("custom_uniforms") or []}
        for message in cs.errors:
            name = message.split("`")[1] if message.count("`") >= 2 else ""
            span = spans.get(name)
            self.warn_once(("custom", message), "EP438", Span(**span) if span else None,
                           f"Custom uniform {message}")
        cs.errors.clear()

    def _scene_meshes(self, scene, meshes: dict | None) -> dict:
        cached = self.scene_meshes
        if cached is not None and cached.scene is scene and (meshes is None or cached.meshes is meshes):
            return cached.gpu
        if meshes is None:
            spr = float((self.manifest.get("settings") or {}).get("sunPathRotation", 0.0) or 0.0)
            meshes = scene_meshes(scene, self.manifest.get("materials") or {}, spr,
                                  lambda: build_scene_meshes(scene, self.block_id, sun_path_rotation=spr))
        if cached is not None:
            self.state_cache.release_owned()
            cached.release()
        self.scene_meshes = SceneMeshes.upload(self.ctx, scene, meshes)
        return self.scene_meshes.gpu
