"""Turn a built manifest (``manifest.json``, ``programs/``, ``assets/``) into GPU programs and run frames.

:meth:`Pipeline.from_manifest` compiles every program of the manifest and prepares the passes;
:meth:`Pipeline.render` runs one frame over a scene and returns the final image. Passes run in
manifest order and dispatch on their ``kind`` (one runner per kind, :data:`Pipeline._RUNNERS`):

* ``clear``: per-frame target clears (IRIS-FORMAT.md §8.2);
* ``geometry``: one scene mesh (``geometry``), frustum-culled per region, with the pass's depth,
  cull and per-attachment blend state; the shadow group draws with the shadow matrices into
  ``shadowtex0`` and its ``shadowcolor`` attachments;
* ``fullscreen``: one triangle over the viewport; ``final`` draws into the RGBA8 output; with
  ``fullscreen="compute"`` (or ``auto`` on NVIDIA) an eligible pass runs as a compute dispatch
  instead (:mod:`enigma_runtime.lowering`);
* ``compute``: a dispatch sized by ``work_groups`` or ``work_groups_render``, then a memory barrier;
* ``copy``: depth snapshots and the end-of-frame alt -> main copies.

Targets a pass lists under ``mipmaps`` get their mip chain just before it, on the side it reads,
with the target's ``mipmap_filter`` (:mod:`enigma_runtime.mipmaps`).

Every sampler a program declares gets its own texture unit: Mesa (and the GL specification) refuse
a draw where two samplers of different types share a unit, and unbound units default to 0.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from enigma_pack.core.diagnostics import Diagnostic, Diagnostics, Span
from enigma_pack.core.driverlog import DriverInfo, log_diagnostics, parse_log
from enigma_pack.core.glsl.prepare import prepare_stage
from enigma_pack.core.vocabulary import BUFFER_ALIASES

from .capture import read_rgba8, read_texture
from .context import IndexedGL, LayeredImageBind
from .mesh import VERTEX_DTYPE
from .lowering import FULLSCREEN_MODES, FullscreenLowering, LoweringEntry
from .mipmaps import MipmapGenerator, image_format
from .state_cache import StateCache, layout_for_geometry
from .targets import RenderTargets, target_specs
from .uniforms import FrameState, UniformWriter, frame_uniforms, pass_uniforms

__all__ = [
    "Pipeline",
    "PipelineError",
    "ProgramError",
    "RenderError",
]

_STAGE_ARGS = {
    "vertex": "vertex_shader",
    "fragment": "fragment_shader",
    "geometry": "geometry_shader",
    "tess_control": "tess_control_shader",
    "tess_eval": "tess_evaluation_shader",
}
_MGL_STAGE = {
    "vertex_shader": "vertex",
    "fragment_shader": "fragment",
    "geometry_shader": "geometry",
    "tess_control_shader": "tess_control",
    "tess_evaluation_shader": "tess_eval",
    "compute_shader": "compute",
}

# GL sampler-type enums that need a non-2D dummy texture.
_SAMPLER_3D = {0x8B5F, 0x8DCB, 0x8DD3}
_SAMPLER_SHADOW = {0x8B61, 0x8B62, 0x8B64, 0x8DC3, 0x8DC4, 0x8DC5}
_SAMPLER_INT = {0x8DC9, 0x8DCA, 0x8DCB, 0x8DCC, 0x8DCE, 0x8DCF}
_SAMPLER_UINT = {0x8DD1, 0x8DD2, 0x8DD3, 0x8DD4, 0x8DD6, 0x8DD7}

_FULLSCREEN_GROUPS = ("begin", "shadowcomp", "prepare", "deferred", "composite", "final")


class PipelineError(RuntimeError):
    """A manifest the runtime cannot execute. ``diagnostics()`` turns it into coded diagnostics."""

    code = "EP440"

    def diagnostics(self) -> list[Diagnostic]:
        diags = Diagnostics()
        diags.emit(self.code, None, str(self))
        return diags.sorted()


class RenderError(PipelineError):
    """The driver rejected a pass while rendering (an incomplete framebuffer, a bad dispatch)."""

    code = "EP440"


class ProgramError(PipelineError):
    """A program of the manifest failed to compile or link on this driver.

    Attributes:
        program: Manifest program key.
        stage: ``vertex``/``fragment``/... of the failing stage, or None for a link failure.
        log: The driver's log, verbatim.
        stages: The manifest's stage records (``source_map`` and ``entry`` per stage).
        texts: The stage texts as compiled, numbered as the driver counts lines
            (:meth:`~enigma_pack.core.glsl.prepare.PreparedStage.numbered`), for column fixes.
        driver: ``vendor``, ``renderer``, ``version``, ``glsl`` of the context (log dialect).
        more: The other programs of the same manifest that failed (raised once, for all).
    """

    code = "EP431"

    def __init__(self, program: str, stage: str | None, log: str, stages: dict | None = None,
                 texts: dict | None = None, driver: dict | None = None) -> None:
        what = f"{stage} shader of `{program}` failed to compile" if stage else f"`{program}` failed to link"
        first = next((ln.strip() for ln in log.splitlines() if ln.strip()), "")
        super().__init__(f"{what}: {first}" if first else what)
        self.program = program
        self.stage = stage
        self.log = log
        self.stages = stages or {}
        self.texts = texts or {}
        self.driver = driver or {}
        self.more: list[ProgramError] = []

    def diagnostics(self) -> list[Diagnostic]:
        """One diagnostic per driver error line, at the pack file and line it came from."""
        record = self.stages.get(self.stage or "", {}) if self.stage else {}
        entry = record.get("entry") or next((r.get("entry") for r in self.stages.values() if r.get("entry")), None)
        fallback = Span(entry, 1, 1) if entry else None
        code = "EP431" if self.stage else "EP432"
        d = self.driver
        family = DriverInfo(d.get("vendor", ""), d.get("renderer", ""), d.get("version", ""), d.get("glsl", "")).family
        entries = parse_log(self.log, family if family != "other" else None)
        subject = f"{self.stage} shader of `{self.program}`" if self.stage else f"Linking `{self.program}`"
        found = log_diagnostics(
            entries, subject=subject, error_code=code, source_map=record.get("source_map"),
            text=self.texts.get(self.stage or "", ""), family=family, fallback=fallback,
            renderer=d.get("renderer") or "driver",
            help_for=lambda e: _COMPAT_HELP if "compatibility profile" in e.message else None)
        if found:
            return sorted(found, key=Diagnostic.sort_key)
        # Errors without a position (link limits such as "Too much shared memory used") still say
        # what went wrong: use them as the message rather than the bare "Linker failed".
        bare = [e.message for e in entries if e.severity == "error"]
        diags = Diagnostics()
        diags.emit(code, fallback, f"{subject}: {'; '.join(bare)}" if bare else str(self),
                   notes=[f"driver: `{ln.strip()}`" for ln in self.log.splitlines() if ln.strip()][:8])
        return diags.sorted()


_COMPAT_HELP = ("The runtime compiles core-profile GLSL; port the program to `#version 330 core` or newer "
                "(compatibility-profile programs are not supported yet)")


def _split_moderngl_error(message: str) -> tuple[str | None, str]:
    """(stage, log) from moderngl's "GLSL Compiler failed\\n\\nfragment_shader\\n=====\\n<log>"."""
    lines = message.splitlines()
    for i, line in enumerate(lines):
        stage = _MGL_STAGE.get(line.strip())
        if stage and i + 1 < len(lines) and set(lines[i + 1].strip()) == {"="}:
            return stage, "\n".join(lines[i + 2:]).strip()
    return None, message.strip()


_LOCAL_SIZE = re.compile(r"layout\s*\(([^)]*local_size_[xyz][^)]*)\)\s*in\s*;")


def _local_size(text: str) -> tuple[int, int, int]:
    size = [1, 1, 1]
    for m in _LOCAL_SIZE.finditer(text):
        for axis, value in re.findall(r"local_size_([xyz])\s*=\s*(\d+)", m.group(1)):
            size["xyz".index(axis)] = max(1, int(value))
    return size[0], size[1], size[2]


_OUT_COLOR = re.compile(r"\bout\s+(?:(?:highp|mediump|lowp)\s+)?\w+\s+(outColor(\d+))\s*;")


@dataclass
class CompiledProgram:
    """One compiled manifest program and the state the pipeline keeps for it."""

    key: str
    program: object
    writer: UniformWriter
    compute: bool = False
    patches: bool = False
    local_size: tuple[int, int, int] = (1, 1, 1)


@dataclass
class GpuMesh:
    """A scene mesh uploaded once: vertex and index buffers, layout, and the CPU regions."""

    mesh: object
    vbo: object
    ibo: object
    fields: list  # (name, offset, size_bytes, moderngl format)
    stride: int
    count: int


@dataclass
class CustomTexture:
    name: str
    texture: object
    dims: int  # 2 or 3
    is_colortex: bool


def _mesh_layout(dtype: np.dtype) -> tuple[np.dtype, list, int]:
    """The moderngl layout of a structured vertex dtype (non-32-bit fields converted)."""
    conv = []
    for name in dtype.names:
        base, shape = dtype.fields[name][0].base, dtype.fields[name][0].shape
        count = int(np.prod(shape)) if shape else 1
        kind = "i4" if base.kind == "i" else ("u4" if base.kind == "u" else "f4")
        conv.append((name, "<" + kind, count))
    conv_dtype = np.dtype(conv)
    fields = []
    for name, kind, count in conv:
        offset = conv_dtype.fields[name][1]
        fields.append((name, offset, 4 * count, f"{count}{kind[1]}"))
    return conv_dtype, fields, conv_dtype.itemsize


def _fullscreen_vertices() -> np.ndarray:
    v = np.zeros(3, VERTEX_DTYPE)
    v["vaPosition"] = [(0.0, 0.0, 0.0), (2.0, 0.0, 0.0), (0.0, 2.0, 0.0)]
    v["vaUV0"] = v["vaPosition"][:, :2]
    v["vaColor"] = 1.0
    v["vaNormal"] = (0.0, 0.0, 1.0)
    v["vaUV2"] = (0, 240)
    v["mc_Entity"] = (-1.0, 0.0, 0.0, 0.0)
    v["mc_midTexCoord"] = (0.5, 0.5)
    v["at_tangent"] = (1.0, 0.0, 0.0, 1.0)
    return v


def _merge_regions(regions) -> list[tuple[int, int]]:
    spans = sorted((int(r.first), int(r.count)) for r in regions if int(r.count) > 0)
    merged: list[list[int]] = []
    for first, count in spans:
        if merged and merged[-1][0] + merged[-1][1] == first:
            merged[-1][1] += count
        else:
            merged.append([first, count])
    return [(f, c) for f, c in merged]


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
    """``isEyeInWater`` and ``eyeBrightness`` from the block around the camera in the scene's world."""
    settings = getattr(scene, "world", None)
    position = getattr(getattr(scene, "camera", None), "position", None)
    if settings is None or position is None:
        return None
    try:
        from .world import WorldSettings, generate_world
    except ImportError:
        return None
    if not isinstance(settings, WorldSettings):
        return None
    world = generate_world(settings)
    name = world.block_at(position).name
    block, sky = world.light_at(position)
    medium = {"minecraft:water": 1, "minecraft:lava": 2, "minecraft:powder_snow": 3}.get(name, 0)
    return {"isEyeInWater": medium, "eyeBrightness": (block * 16, sky * 16)}


def _lightmap_data(daylight: float) -> np.ndarray:
    level = np.arange(16, dtype=np.float64) / 15.0
    bright = level / (4.0 - 3.0 * level)
    block = bright[None, :, None] * np.array([1.0, 0.85, 0.65])
    night = np.array([0.06, 0.07, 0.12])
    sky = bright[:, None, None] * (night + (1.0 - night) * daylight)
    rgb = np.clip(block + sky + 0.03, 0.0, 1.0)
    out = np.ones((16, 16, 4))
    out[..., :3] = rgb
    # Rows are sky light, columns block light: u = block, v = sky.
    return (out * 255.0 + 0.5).astype(np.uint8)


class Pipeline:
    """A manifest ready to render: programs compiled, passes prepared, targets created on demand.

    Use :meth:`from_manifest`; then :meth:`render` once per frame.

    Attributes:
        manifest: The manifest data.
        root: The manifest's folder (``programs/`` and ``assets/`` are read from there).
        size: Output size in pixels.
        diagnostics: Warnings collected while preparing and rendering (EP433-EP447).
        state_cache: Per-draw GL state and vertex arrays (:class:`enigma_runtime.state_cache.StateCache`);
            ``state_cache.stats()`` counts hits and misses.
        observers: Called after every pass (``after_pass(pipeline, index, spec)``) and at the end
            of each frame (``after_frame(pipeline)``); see :mod:`enigma_runtime.debug`.
        last_timings: Pass id -> GPU milliseconds of the last ``render(..., timings=True)``.
        timing_method: ``"auto"`` (default), ``"query"`` or ``"sync"``: how those are measured
            (:class:`enigma_runtime.debug.PassTimer`).
        cull_camera: A camera that culls terrain regions instead of the scene camera (debugging).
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
        self._custom: dict[tuple[str, str], CustomTexture | None] = {}
        self._scene_cache: tuple[object, object, dict] | None = None
        self._atlas = None
        self._atlas_size = (0, 0)
        self._aux: dict[str, object] = {}
        self._fullscreen_vbo = None
        self._output = None
        self._output_fbo = None
        self._latest: dict[str, str] = {}
        self._written_before: list[set[str]] = []
        self._final_done = False
        self._center_read = False
        self._frame = None
        self.mipmaps = MipmapGenerator(ctx)
        self.lowering: FullscreenLowering | None = None
        self.state_cache = StateCache(ctx)
        self.observers: list = []
        self.last_timings: dict[str, float] | None = None
        # Program key -> stages rewritten from the compatibility profile (runtime/compat.py).
        self.compat_programs: dict[str, list[str]] = {}
        # Custom images (`image.<name>`): name -> (texture, layout, manifest record), made on first use.
        self._images: dict[str, tuple] | None = None
        self._layered = None  # context.LayeredImageBind, made when a 3D image is first bound
        self._image_samplers: dict[str, object] = {}
        # Shader storage buffers (`bufferObject.<index>`): index -> buffer, made and zeroed once.
        self._buffers: dict[int, object] | None = None
        # How `render(timings=True)` measures: "query" (GL timer queries), "sync" (finish + wall
        # time per pass) or "auto" (sync on a CPU rasteriser, where queries mislead).
        self.timing_method = "auto"
        self.cull_camera = None
        self._timer = None
        self._report_formats()
        self._plan_written()

    # -- construction -----------------------------------------------------------------------

    @classmethod
    def from_manifest(cls, manifest: dict, root, ctx, size: tuple[int, int], diagnostics: Diagnostics | None = None,
                      fullscreen: str = "auto") -> "Pipeline":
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

        Raises:
            ValueError: ``fullscreen`` is not ``auto``, ``fragment`` or ``compute``.
            ProgramError: A program fails to compile or link; it carries the driver log, and
                ``more`` holds the other failing programs.
        """
        if fullscreen not in FULLSCREEN_MODES:
            raise ValueError(f"fullscreen must be one of {', '.join(FULLSCREEN_MODES)}, not {fullscreen!r}")
        pipe = cls(manifest, Path(root), ctx, size, diagnostics if diagnostics is not None else Diagnostics())
        try:
            pipe._compile_all()
            pipe.lowering = FullscreenLowering.plan(pipe, fullscreen)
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

    def _plan_written(self) -> None:
        written: set[str] = set()
        for spec in self.passes:
            self._written_before.append(set(written))
            for a in spec.get("attachments") or []:
                written.add(a.get("target", ""))

    def _compile_all(self) -> None:
        # Compile everything before failing, so one run reports every broken program.
        failures: list[ProgramError] = []
        for key, record in sorted((self.manifest.get("programs") or {}).items()):
            try:
                self.programs[key] = self._compile(key, record)
            except ProgramError as exc:
                failures.append(exc)
        if failures:
            first = failures[0]
            first.more = failures[1:]
            raise first

    def _driver_info(self) -> dict:
        info = self.ctx.info
        return {"vendor": info.get("GL_VENDOR", ""), "renderer": info.get("GL_RENDERER", ""),
                "version": info.get("GL_VERSION", ""), "glsl": info.get("GL_SHADING_LANGUAGE_VERSION", "")}

    def _read_stage(self, record: dict) -> str:
        path = self.root / str(record.get("path", ""))
        try:
            return path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise PipelineError(f"Program text `{record.get('path')}` of the manifest cannot be read: {exc}") from None

    def _compile(self, key: str, record: dict) -> CompiledProgram:
        import moderngl

        stages = record.get("stages") or {}
        # The one source preparation lint compiles too (unused functions removed as Iris does,
        # compatibility-profile stages rewritten for the core context), every line kept.
        prepared = {stage: prepare_stage(self._read_stage(rec), stage) for stage, rec in stages.items()}
        texts = {stage: p.text for stage, p in prepared.items()}
        numbered = {stage: p.numbered() for stage, p in prepared.items()}
        rewritten = [stage for stage, p in prepared.items() if p.rewritten]
        if rewritten:
            self.compat_programs[key] = rewritten
        try:
            if "compute" in texts:
                program = self.ctx.compute_shader(texts["compute"])
                return CompiledProgram(key, program, UniformWriter(program), compute=True,
                                       local_size=_local_size(texts["compute"]))
            if "vertex" not in texts or "fragment" not in texts:
                raise ProgramError(key, None, "the manifest gives no vertex and fragment stage", stages, texts)
            outputs = {m.group(1): int(m.group(2)) for m in _OUT_COLOR.finditer(texts["fragment"])}
            kwargs = {_STAGE_ARGS[s]: t for s, t in texts.items() if s in _STAGE_ARGS}
            program = self.ctx.program(fragment_outputs=outputs or None, **kwargs)
        except moderngl.Error as exc:
            stage, log = _split_moderngl_error(str(exc))
            raise ProgramError(key, stage, log, stages, numbered, self._driver_info()) from None
        except KeyError as exc:
            # moderngl's include expansion found an active `#include` the flattener left behind.
            raise ProgramError(key, None, f"moderngl: {exc.args[0] if exc.args else exc}", stages, texts,
                               self._driver_info()) from None
        return CompiledProgram(key, program, UniformWriter(program), patches="tess_control" in texts or "tess_eval" in texts)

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
               timings: bool = False) -> np.ndarray:
        """Render one frame of ``scene`` and return the final image.

        Args:
            scene: A scene (``enigma_runtime.scene.Scene`` or anything with ``camera``,
                ``time_ticks``, ``rain``).
            meshes: Geometry name -> mesh; built with ``enigma_runtime.mesh.build_scene_meshes``
                (with this manifest's block IDs) when omitted, and cached per scene.
            atlas: ``(H, W, 4)`` uint8 block atlas; ``enigma_runtime.atlas.block_atlas()`` when omitted.
            timings: Wrap every pass in a GL timer query; :attr:`last_timings` then maps pass id
                to GPU milliseconds for this frame (``enigma_runtime.debug.render_frames`` takes
                the median over frames).

        Returns:
            ``(H, W, 4)`` uint8 RGBA, top row first.

        Raises:
            RenderError: The driver rejected a pass.
        """
        import moderngl

        gpu = self._scene_meshes(scene, meshes)
        self._ensure_atlas(atlas)
        frame = frame_uniforms(scene, self.manifest, self.size, self.state, self._atlas_size, _eye_environment(scene))
        self._frame = frame
        self._report_custom_errors()
        self.targets.fog_color = tuple(frame.values["fogColor"])
        self._clear_images()
        self._bind_buffers()
        self._latest = {}
        self._final_done = False
        self._center_read = False
        if "lightmap" in self._aux:
            self._update_lightmap(frame)
        timer = self._pass_timer() if timings else None
        for index, spec in enumerate(self.passes):
            runner = self._RUNNERS.get(spec.get("kind", ""))
            if runner is None:
                continue
            try:
                if timer is not None:
                    with timer.measure(index):
                        runner(self, index, spec, frame, gpu)
                else:
                    runner(self, index, spec, frame, gpu)
            except moderngl.Error as exc:
                raise RenderError(f"Pass `{spec.get('id')}` failed on the driver: {exc}") from None
            for observer in self.observers:
                observer.after_pass(self, index, spec)
        if not self._final_done:
            self._present_colortex0()
        for observer in self.observers:
            observer.after_frame(self)
        self.targets.reset_filters()
        self.mipmaps.reset_filters()
        self.ctx.finish()
        if timer is not None:
            self.last_timings = timer.collect(self.passes)
            if not timer.available:
                self._warn_once(("timer",), "EP446", None,
                                "This driver offers no GL timer queries; pass timings are empty")
        self.state.frame += 1
        return read_rgba8(self._output_texture())

    def cull_stats(self):
        """Terrain regions of the last frame kept and dropped by the culling camera.

        Returns:
            ``enigma_runtime.debug.CullStats`` (``visible``, ``culled``); the culling camera is
            :attr:`cull_camera` when set, else the scene camera.
        """
        from .debug import cull_stats

        return cull_stats(self)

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
        if self._scene_cache is not None:
            for gm in self._scene_cache[2].values():
                if gm is not None:
                    gm.vbo.release()
                    gm.ibo.release()
        for obj in list(self._aux.values()) + [self._atlas, self._output_fbo, self._output, self._fullscreen_vbo]:
            if obj is not None:
                obj.release()
        for tex, _layout, _record in (self._images or {}).values():
            tex.release()
        self._images = None
        self._image_samplers = {}
        for buf in (self._buffers or {}).values():
            buf.release()
        self._buffers = None
        shared = {id(t) for t in self._aux.values()} | {id(self._atlas)}
        for ct in self._custom.values():
            # The lightmap and atlas resources are the runtime's own textures, released with them.
            if ct is not None and id(ct.texture) not in shared:
                ct.texture.release()
        self.programs.clear()
        self._aux.clear()
        self._custom.clear()
        self._scene_cache = None
        self._atlas = self._output = self._output_fbo = self._fullscreen_vbo = None

    # -- helpers -----------------------------------------------------------------------------

    def _pass_timer(self):
        from .debug import PassTimer, timing_method_for

        method = self.timing_method if self.timing_method != "auto" else timing_method_for(self.ctx)
        if self._timer is None or self._timer.method != method:
            if self._timer is not None:
                self._timer.release()
            self._timer = PassTimer(self.ctx, method)
        self._timer.start_frame()
        return self._timer

    def _warn_once(self, key, code: str, span: Span | None, message: str, help: str | None = None) -> None:
        if key in self._warned:
            return
        self._warned.add(key)
        self.diagnostics.emit(code, span, message, help=help)

    def _report_custom_errors(self) -> None:
        cs = self.state.custom_state
        if cs is None:
            return
        spans = {r["name"]: r.get("span") for r in self.manifest.get("custom_uniforms") or []}
        for message in cs.errors:
            name = message.split("`")[1] if message.count("`") >= 2 else ""
            span = spans.get(name)
            self._warn_once(("custom", message), "EP438", Span(**span) if span else None,
                            f"Custom uniform {message}")
        cs.errors.clear()

    def _output_texture(self):
        if self._output is None:
            self._output = self.ctx.texture(self.size, 4)
            self._output_fbo = self.ctx.framebuffer(color_attachments=[self._output])
            self._output_fbo.clear(0.0, 0.0, 0.0, 1.0)
        return self._output

    def _present_colortex0(self) -> None:
        self._output_texture()
        if self.targets.has("colortex0"):
            side = self._latest.get("colortex0", "main")
            fbo, size, _ = self.targets.framebuffer([("colortex0", side)], None)
            if size == self.size:
                self.ctx.copy_framebuffer(self._output_fbo, fbo)

    def _scene_meshes(self, scene, meshes: dict | None) -> dict:
        if self._scene_cache is not None and self._scene_cache[0] is scene and (meshes is None or self._scene_cache[1] is meshes):
            return self._scene_cache[2]
        if meshes is None:
            from .mesh import build_scene_meshes

            spr = float((self.manifest.get("settings") or {}).get("sunPathRotation", 0.0) or 0.0)
            meshes = build_scene_meshes(scene, self.block_id, sun_path_rotation=spr)
        if self._scene_cache is not None:
            self.state_cache.release_owned()
            for gm in self._scene_cache[2].values():
                if gm is not None:
                    gm.vbo.release()
                    gm.ibo.release()
        gpu = {name: self._upload(mesh) for name, mesh in meshes.items()}
        self._scene_cache = (scene, meshes, gpu)
        return gpu

    def _upload(self, mesh) -> GpuMesh | None:
        vertices = getattr(mesh, "vertices", None)
        indices = getattr(mesh, "indices", None)
        if vertices is None or indices is None or len(vertices) == 0 or len(indices) == 0:
            return None
        dtype, fields, stride = _mesh_layout(vertices.dtype)
        data = np.zeros(len(vertices), dtype)
        for name in dtype.names:
            data[name] = vertices[name]
        vbo = self.ctx.buffer(data.tobytes())
        ibo = self.ctx.buffer(np.ascontiguousarray(indices, dtype=np.uint32).tobytes())
        return GpuMesh(mesh, vbo, ibo, fields, stride, len(indices))

    def _ensure_atlas(self, atlas: np.ndarray | None, force: bool = False) -> None:
        import moderngl

        if self._atlas is not None and atlas is None:
            return
        if atlas is None:
            if not force and not any("gtexture" in cp.writer.samplers or "texture" in cp.writer.samplers
                                     or "tex" in cp.writer.samplers for cp in self.programs.values()):
                return
            from .atlas import block_atlas

            atlas = block_atlas()
        atlas = np.ascontiguousarray(atlas, dtype=np.uint8)
        if self._atlas is not None:
            # A custom texture bound to the atlas resource must not keep the released texture.
            self._custom = {k: v for k, v in self._custom.items() if v is None or v.texture is not self._atlas}
            self._atlas.release()
        h, w = atlas.shape[:2]
        # Row 0 of the atlas is uploaded first, so v = 0 is the atlas's top row, as in Minecraft.
        tex = self.ctx.texture((w, h), 4, atlas.tobytes())
        tex.build_mipmaps()
        tex.filter = (moderngl.NEAREST_MIPMAP_LINEAR, moderngl.NEAREST)
        self._atlas = tex
        self._atlas_size = (w, h)

    def _aux_texture(self, name: str):
        """Small generated textures: lightmap, flat normals/specular, and typed dummies."""
        tex = self._aux.get(name)
        if tex is not None:
            return tex
        ctx = self.ctx
        if name == "lightmap":
            tex = ctx.texture((16, 16), 4, _lightmap_data(1.0).tobytes())
        elif name == "normals":
            tex = ctx.texture((1, 1), 4, bytes([128, 128, 255, 255]))
        elif name == "specular":
            tex = ctx.texture((1, 1), 4, bytes([0, 0, 0, 0]))
        elif name == "dummy3d":
            tex = ctx.texture3d((1, 1, 1), 4, bytes(4))
        elif name == "dummy_shadow":
            tex = ctx.depth_texture((1, 1), np.ones(1, np.float32).tobytes())
            tex.compare_func = "<="
        elif name == "dummy_int":
            tex = ctx.texture((1, 1), 4, bytes(16), dtype="i4")
        elif name == "dummy_uint":
            tex = ctx.texture((1, 1), 4, bytes(16), dtype="u4")
        else:
            tex = ctx.texture((1, 1), 4, bytes(4))
        self._aux[name] = tex
        if name == "lightmap" and self._frame is not None:
            self._update_lightmap(self._frame)
        return tex

    def _update_lightmap(self, frame) -> None:
        from .uniforms import _daylight, celestial

        cel = celestial(frame.values["worldTime"])
        daylight = _daylight(cel.sky_angle) * (1.0 - frame.values["rainStrength"] * 0.3125)
        self._aux["lightmap"].write(_lightmap_data(daylight).tobytes())

    # -- custom textures ----------------------------------------------------------------------

    def _custom_texture(self, name: str, stage: str) -> CustomTexture | None:
        key = (name, stage)
        if key in self._custom:
            return self._custom[key]
        entries = [t for t in self.manifest.get("textures") or [] if t.get("name") == name]
        entry = next((t for t in entries if t.get("stage") == stage), None) or next(
            (t for t in entries if t.get("stage") == "*"), None)
        result = self._load_custom(entry) if entry is not None else None
        self._custom[key] = result
        return result

    def _load_custom(self, entry: dict) -> CustomTexture | None:
        import moderngl

        span = Span(**entry["span"]) if isinstance(entry.get("span"), dict) else None
        name = entry["name"]
        is_colortex = name.startswith("colortex") or name in BUFFER_ALIASES
        kind = entry.get("kind")
        if kind == "resource":
            if entry.get("resource_kind") == "lightmap":
                return CustomTexture(name, self._aux_texture("lightmap"), 2, is_colortex)
            if entry.get("resource_kind") == "atlas":
                if self._atlas is None:
                    self._ensure_atlas(None, force=True)
                return CustomTexture(name, self._atlas, 2, is_colortex)
            self._warn_once(("resource", entry.get("resource")), "EP436", span,
                            f"Resource texture `{entry.get('resource')}` is not available in the runtime; `{name}` reads black")
            return None
        path = self.root / str(entry.get("path", ""))
        try:
            data = path.read_bytes()
        except OSError as exc:
            self._warn_once(("texture", name, entry.get("stage")), "EP435", span,
                            f"Texture `{entry.get('source', path.name)}` for `{name}` cannot be read: {exc.strerror or exc}")
            return None
        try:
            if kind == "raw":
                tex, dims = self._raw_texture(entry, data)
            else:
                tex, dims = self._png_texture(data), 2
        except (ValueError, OSError) as exc:
            self._warn_once(("texture", name, entry.get("stage")), "EP435", span,
                            f"Texture `{entry.get('source', path.name)}` for `{name}` cannot be loaded: {exc}")
            return None
        nearest = entry.get("filter") == "nearest"
        wrap = entry.get("wrap", "repeat") != "clamp"
        if entry.get("mipmaps") and dims == 2:
            tex.build_mipmaps()
            tex.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST) if nearest else (
                moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        else:
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST) if nearest else (moderngl.LINEAR, moderngl.LINEAR)
        tex.repeat_x = tex.repeat_y = wrap
        if dims == 3:
            tex.repeat_z = wrap
        return CustomTexture(name, tex, dims, is_colortex)

    def _png_texture(self, data: bytes):
        import io

        from PIL import Image, UnidentifiedImageError

        try:
            with Image.open(io.BytesIO(data)) as img:
                img = img.convert("RGBA")
                w, h = img.size
                pixels = img.tobytes()
        except (UnidentifiedImageError, Image.DecompressionBombError) as exc:
            raise ValueError(f"not a readable image ({exc})") from None
        # Top row first, as Minecraft uploads images.
        return self.ctx.texture((w, h), 4, pixels)

    _RAW_TYPES = {"UNSIGNED_BYTE": ("u1", 1), "BYTE": ("i1", 1), "UNSIGNED_SHORT": ("u2", 2), "SHORT": ("i2", 2),
                  "UNSIGNED_INT": ("u4", 4), "INT": ("i4", 4), "HALF_FLOAT": ("f2", 2), "FLOAT": ("f4", 4)}
    _RAW_COMPONENTS = {"RED": 1, "R": 1, "RG": 2, "RGB": 3, "RGBA": 4, "BGR": 3, "BGRA": 4,
                       "RED_INTEGER": 1, "RG_INTEGER": 2, "RGB_INTEGER": 3, "RGBA_INTEGER": 4}

    def _raw_texture(self, entry: dict, data: bytes):
        from enigma_pack.core.formats import FORMATS, canonical_format

        raw = [str(x).upper() for x in entry.get("raw") or []]
        if len(raw) < 5:
            raise ValueError("the raw texture spec is incomplete")
        target, internal, pixel_format, pixel_type = raw[0], raw[1], raw[-2], raw[-1]
        try:
            dims = [int(x) for x in raw[2:-2]]
        except ValueError:
            raise ValueError("raw texture sizes must be whole numbers") from None
        if not dims or any(d < 1 or d > 16384 for d in dims) or len(dims) > 3:
            raise ValueError(f"raw texture size {'x'.join(map(str, dims))} is out of range")
        if pixel_type not in self._RAW_TYPES or pixel_format not in self._RAW_COMPONENTS:
            raise ValueError(f"pixel format `{pixel_format}` / type `{pixel_type}` is not supported")
        np_kind, nbytes = self._RAW_TYPES[pixel_type]
        comps = self._RAW_COMPONENTS[pixel_format]
        expected = int(np.prod(dims)) * comps * nbytes
        if len(data) < expected:
            raise ValueError(f"the file holds {len(data)} bytes, `{' '.join(raw)}` needs {expected}")
        info = FORMATS.get(canonical_format(internal) or "")
        if np_kind in ("u1", "i1", "u2", "i2") and (info is None or not info.integer):
            # Normalized storage: upload as the normalized moderngl kinds.
            dtype = {"u1": "f1", "i1": "ni1", "u2": "nu2", "i2": "ni2"}[np_kind]
        else:
            dtype = np_kind
        payload = data[:expected]
        if target == "TEXTURE_3D" and len(dims) == 3:
            return self.ctx.texture3d(tuple(dims), comps, payload, alignment=1, dtype=dtype), 3
        w = dims[0]
        h = dims[1] if len(dims) > 1 else 1
        return self.ctx.texture((w, h), comps, payload, alignment=1, dtype=dtype), 2

    # -- sampler and image binding -------------------------------------------------------------

    def _side(self, name: str, spec: dict) -> str:
        reads = spec.get("reads") or {}
        return reads.get(name) or self._latest.get(name, "main")

    def _target_for(self, name: str, spec: dict, program: CompiledProgram) -> str | None:
        """The target a sampler name reads, after Iris's aliases."""
        fullscreen = spec.get("kind") in ("fullscreen", "compute")
        if name in BUFFER_ALIASES:
            return f"colortex{BUFFER_ALIASES[name]}"
        if name == "gdepthtex":
            return "depthtex0"
        if name == "shadow":
            return "shadowtex1" if "watershadow" in program.writer.samplers else "shadowtex0"
        if name == "watershadow":
            return "shadowtex0"
        if name == "shadowcolor":
            return "shadowcolor0"
        if name in ("texture", "gtexture", "tex") and fullscreen:
            return "colortex0"
        return name

    def _sampler_texture(self, index: int, name: str, gl_type: int, spec: dict, program: CompiledProgram):
        stage = spec.get("texture_stage", "")
        if name in (spec.get("textures") or ()):
            ct = self._custom_texture(name, stage)
            wants_3d = gl_type in _SAMPLER_3D
            if ct is not None and (ct.dims == 3) == wants_3d:
                # Iris drops a colortex override once the buffer has been written earlier in the frame.
                target = self._target_for(name, spec, program) or name
                if not (ct.is_colortex and target in self._written_before[index]):
                    return ct.texture
        target = self._target_for(name, spec, program)
        if target is not None and self.targets.has(target):
            return self.targets.texture(target, self._side(target, spec))
        if name in ("gtexture", "texture", "tex") and self._atlas is not None:
            return self._atlas
        if name in ("lightmap", "normals", "specular"):
            return self._aux_texture(name)
        if gl_type in _SAMPLER_3D:
            return self._aux_texture("dummy3d")
        if gl_type in _SAMPLER_SHADOW:
            return self._aux_texture("dummy_shadow")
        if gl_type in _SAMPLER_INT:
            return self._aux_texture("dummy_int")
        if gl_type in _SAMPLER_UINT:
            return self._aux_texture("dummy_uint")
        return self._aux_texture("dummy2d")

    def _bind(self, index: int, cp: CompiledProgram, spec: dict) -> None:
        unit = 0
        images = self._custom_images()
        by_sampler = self._image_samplers
        for name, member in cp.writer.samplers.items():
            tex = by_sampler.get(name) or self._sampler_texture(index, name, member.gl_type, spec, cp)
            tex.use(location=unit)
            cp.writer.set_unit(name, unit)
            unit += 1
        image_unit = 0
        for name in cp.writer.images:
            target = None
            if name.startswith("colorimg") and name[8:].isdigit():
                target = f"colortex{int(name[8:])}"
            elif name.startswith("shadowcolorimg") and name[14:].isdigit():
                target = f"shadowcolor{int(name[14:])}"
            if name in images:
                tex, layout, _rec = images[name]
                fmt = image_format(layout)
                if len(getattr(tex, "size", ())) == 3 and fmt is not None:
                    # Every slice of a 3D image must be reachable: bind it layered.
                    if self._layered is None:
                        self._layered = LayeredImageBind()
                    if self._layered.available:
                        self._layered.bind(image_unit, tex.glo, fmt.gl_enum)
                    else:
                        tex.bind_to_image(image_unit, read=True, write=True, format=fmt.gl_enum)
                else:
                    tex.bind_to_image(image_unit, read=True, write=True, format=fmt.gl_enum if fmt else 0)
                cp.writer.set_unit(name, image_unit)
                image_unit += 1
                continue
            if target is None or not self.targets.has(target):
                continue
            tex = self.targets.texture(target, self._side(target, spec))
            # An explicit format: moderngl's default names RGB16F for an R11F_G11F_B10F texture,
            # an invalid image format that drops every store.
            fmt = image_format(self.targets.specs[target].layout)
            tex.bind_to_image(image_unit, read=True, write=True, format=fmt.gl_enum if fmt else 0)
            cp.writer.set_unit(name, image_unit)
            image_unit += 1

    def _custom_images(self) -> dict[str, tuple]:
        """The manifest's custom images as textures (created once; 2D or 3D, sized in texels or
        relative to the frame). 1D images are reported and left out."""
        if self._images is not None:
            return self._images
        from .formats import layout_for

        self._images = {}
        self._image_samplers = {}  # sampler name -> texture, looked up for every pass
        for rec in self.manifest.get("images") or []:
            layout = layout_for(str(rec.get("format", "RGBA8")))
            size = rec.get("size") or [1, 1]
            if rec.get("relative"):
                dims = (max(1, round(self.size[0] * float(size[0]))), max(1, round(self.size[1] * float(size[1]))))
            else:
                dims = tuple(int(x) for x in size)
            span = Span(**rec["span"]) if rec.get("span") else None
            if len(dims) == 1 or layout.depth or layout.padded:
                why = "1D images" if len(dims) == 1 else f"format `{rec.get('format')}` as an image"
                self._warn_once(("image", rec.get("name")), "EP435", span,
                                f"Custom image `{rec.get('name')}`: the runtime does not support {why}; it is not created")
                continue
            if len(dims) == 3:
                tex = self.ctx.texture3d(dims, layout.components, dtype=layout.dtype)
            else:
                tex = self.ctx.texture(dims, layout.components, dtype=layout.dtype, internal_format=layout.internal_format)
            # Integer textures must be sampled nearest (linear filtering leaves them incomplete).
            if layout.integer:
                import moderngl

                tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._images[str(rec["name"])] = (tex, layout, rec)
            if rec.get("sampler"):
                self._image_samplers[str(rec["sampler"])] = tex
            self._zero_image(tex, layout, dims)
        return self._images

    def _zero_image(self, tex, layout, dims) -> None:
        itemsize = {"f1": 1, "u1": 1, "i1": 1, "f2": 2, "u2": 2, "i2": 2, "f4": 4, "u4": 4, "i4": 4}.get(
            layout.dtype.lstrip("n"), 4)
        count = layout.components * itemsize
        for d in dims:
            count *= d
        tex.write(bytes(count))

    def _bind_buffers(self) -> None:
        """Create the manifest's storage buffers once (zeroed; their contents persist across
        frames, as in Iris) and bind each at its index for every program of the frame."""
        if self._buffers is None:
            self._buffers = {}
            for rec in self.manifest.get("buffers") or []:
                size = int(rec.get("size", 0))
                if rec.get("relative"):
                    sx, sy = (float(v) for v in (rec.get("scale") or [1.0, 1.0]))
                    size *= max(1, math.ceil(self.size[0] * sx)) * max(1, math.ceil(self.size[1] * sy))
                if not 1 <= size <= (1 << 30):
                    span = Span(**rec["span"]) if rec.get("span") else None
                    self._warn_once(("buffer", rec.get("index")), "EP435", span,
                                    f"Storage buffer {rec.get('index')} would be {size} bytes at this size; it is not created")
                    continue
                buf = self.ctx.buffer(reserve=size)
                buf.clear()
                self._buffers[int(rec["index"])] = buf
        for index, buf in self._buffers.items():
            buf.bind_to_storage_buffer(binding=index)

    def _clear_images(self) -> None:
        """Iris clears the images declared with clear=true at the start of every frame."""
        for tex, layout, rec in self._custom_images().values():
            if rec.get("clear"):
                size = tuple(tex.size) if hasattr(tex, "size") else ()
                self._zero_image(tex, layout, size)

    def _uniforms(self, cp: CompiledProgram, frame, overlay: dict) -> None:
        values = dict(frame.values)
        values.update(overlay)
        cp.writer.apply(values)
        for name in cp.writer.mismatched:
            self._warn_once(("uniform", cp.key, name), "EP437", None,
                            f"Program `{cp.key}` declares `{name}` with a type the runtime cannot convert to; it stays unset",
                            help="Declare it as Iris does (IRIS-FORMAT.md §9)")

    def _mipmaps(self, spec: dict) -> None:
        targets = self.manifest.get("targets") or {}
        for name in spec.get("mipmaps") or []:
            if self.targets.has(name):
                target = self.targets.specs[name]
                texture = self.targets.texture(name, self._side(name, spec))
                mip_filter = str((targets.get(name) or {}).get("mipmap_filter", "box"))
                self.mipmaps.generate(texture, target.layout, mip_filter, target.nearest)

    def _apply_state(self, spec: dict, cp: CompiledProgram, layout: str, colors: list[tuple[str, str]],
                     depth: str | None, final: bool = False):
        """Look up the pass's cached state (:mod:`enigma_runtime.state_cache`), set it, and return it."""
        formats = ["RGBA8"] if final else [
            self.targets.specs[n].layout.name if self.targets.has(n) else "RGBA8" for n, _side in colors]
        depth_format = self.targets.specs[depth].layout.name if depth is not None else None
        state = self.state_cache.state(cp.key, cp.program, layout, spec, formats, depth_format)
        if not state.apply(self.ctx, self.indexed):
            self._warn_once(("indexed", spec.get("id")), "EP441", None,
                            f"Pass `{spec.get('id')}` blends its attachments differently, but this driver "
                            "offers no per-buffer blend state; every attachment blends like the first")
        return state

    # -- pass runners --------------------------------------------------------------------------

    def _run_clear(self, index: int, spec: dict, frame, gpu: dict) -> None:
        self.targets.clear_frame()

    def _run_copy(self, index: int, spec: dict, frame, gpu: dict) -> None:
        copy = spec.get("copy")
        if isinstance(copy, dict):
            src, dst = copy.get("from", ""), copy.get("to", "")
            if self.targets.has(src) and self.targets.has(dst):
                if self.targets.specs[src].layout.depth and self.targets.specs[dst].layout.depth:
                    self.targets.copy_depth(src, dst)
                else:
                    dst_fbo = self.targets.framebuffer([(dst, "main")], None)[0]
                    src_fbo = self.targets.framebuffer([(src, self._latest.get(src, "main"))], None)[0]
                    self.ctx.copy_framebuffer(dst_fbo, src_fbo)
        for c in spec.get("copies") or []:
            target = c.get("target", "")
            if self.targets.has(target):
                self.targets.copy_color(target, c.get("from", "alt"), c.get("to", "main"))
                self._latest[target] = self.targets.side_of(target, c.get("to", "main"))

    def _attachments(self, spec: dict) -> list[tuple[str, str]]:
        out = []
        for a in sorted(spec.get("attachments") or [], key=lambda a: a.get("slot", 0)):
            name = a.get("target", "")
            if not self.targets.has(name):
                self._warn_once(("attach", spec.get("id"), name), "EP442", None,
                                f"Pass `{spec.get('id')}` writes `{name}`, which the manifest does not allocate; "
                                "its output is dropped")
            out.append((name, a.get("side", "main")))
        return out

    def _framebuffer(self, spec: dict, colors: list[tuple[str, str]], depth: str | None):
        fbo, size, substituted = self.targets.framebuffer(colors, depth, self.size)
        for name in substituted:
            if self.targets.has(name):
                self._warn_once(("size", spec.get("id"), name), "EP434", None,
                                f"Pass `{spec.get('id')}` writes `{name}` at a different size from its other "
                                "attachments; that output is dropped",
                                help="Give every buffer a pass writes the same `size.buffer` setting")
        return fbo, size

    def _run_geometry(self, index: int, spec: dict, frame, gpu: dict) -> None:
        import moderngl

        cp = self.programs.get(spec.get("program", ""))
        mesh = gpu.get(spec.get("geometry", ""))
        if cp is None or mesh is None:
            return
        shadow = spec.get("group") == "shadow"
        depth = "shadowtex0" if shadow else "depthtex0"
        depth = depth if self.targets.has(depth) else None
        colors = self._attachments(spec)
        if not colors and depth is None:
            return
        self._mipmaps(spec)
        fbo, size = self._framebuffer(spec, colors, depth)
        fbo.viewport = (0, 0, size[0], size[1])
        fbo.depth_mask = bool((spec.get("depth") or {}).get("write", False))
        fbo.use()
        layout = self.state_cache.layouts.matching(layout_for_geometry(spec.get("geometry")), mesh.fields,
                                                   mesh.stride)
        state = self._apply_state(spec, cp, layout.name, colors, depth)
        overlay, world_to_clip = pass_uniforms(frame, spec, getattr(mesh.mesh, "origin", None))
        self._uniforms(cp, frame, overlay)
        self._bind(index, cp, spec)
        vao = state.vertex_array(mesh.vbo, mesh.ibo, owner=mesh)
        mode = moderngl.PATCHES if cp.patches else moderngl.TRIANGLES
        cull = self._cull_matrix(spec, mesh.mesh, world_to_clip)
        for first, count in _merge_regions(self._visible(mesh.mesh, cull)):
            vao.render(mode, vertices=count, first=first)
        for name, side in colors:
            if self.targets.has(name):
                self._latest[name] = self.targets.side_of(name, side)
        fbo.depth_mask = True

    def _visible(self, mesh, world_to_clip):
        regions = getattr(mesh, "regions", None)
        if regions is None:
            count = len(getattr(mesh, "indices", ()))
            return [_Span(0, count)]
        try:
            from .mesh import visible_regions
        except ImportError:
            return regions
        return visible_regions(mesh, world_to_clip.astype(np.float32))

    def _cull_matrix(self, spec: dict, mesh, world_to_clip):
        """The matrix a geometry pass culls with: :attr:`cull_camera`'s for terrain when set."""
        terrain = str(spec.get("geometry", "")).startswith("terrain")
        if self.cull_camera is None or spec.get("group") == "shadow" or not terrain:
            return world_to_clip
        from .debug import camera_world_to_clip
        from .uniforms import translation

        origin = np.asarray(getattr(mesh, "origin", (0.0, 0.0, 0.0)), np.float64)
        return camera_world_to_clip(self.cull_camera, self.size[0] / self.size[1]) @ translation(origin)

    def _fullscreen_vao(self, state):
        if self._fullscreen_vbo is None:
            self._fullscreen_vbo = self.ctx.buffer(_fullscreen_vertices().tobytes())
        return state.vertex_array(self._fullscreen_vbo)

    def _read_center_depth(self, frame) -> None:
        """``centerDepthSmooth``: the depth at the screen centre once the opaque world is drawn."""
        self._center_read = True
        if not self.targets.has("depthtex0"):
            return
        if not any("centerDepthSmooth" in cp.writer.uniforms for cp in self.programs.values()):
            return
        tex = self.targets.texture("depthtex0")
        fbo = self.targets.depth_framebuffer("depthtex0")
        w, h = tex.size
        raw = fbo.read(viewport=(w // 2, h // 2, 1, 1), attachment=-1, dtype="f4")
        depth = float(np.frombuffer(raw, np.float32)[0])
        half_life = float((self.manifest.get("settings") or {}).get("centerDepthHalflife", 1.0) or 0.0)
        prev = self.state.center_depth
        if prev is None or half_life <= 0:
            value = depth
        else:
            value = depth + (prev - depth) * 0.5 ** ((1.0 / 60.0) / half_life)
        self.state.center_depth = value
        frame.values["centerDepthSmooth"] = value

    def _run_fullscreen(self, index: int, spec: dict, frame, gpu: dict) -> None:
        cp = self.programs.get(spec.get("program", ""))
        if cp is None:
            return
        if not self._center_read and spec.get("group") in ("deferred", "composite", "final"):
            self._read_center_depth(frame)
        self._mipmaps(spec)
        if self.lowering is not None and self.lowering.run(self, index, spec, frame):
            return
        final = spec.get("group") == "final"
        if final:
            self._output_texture()
            fbo, size = self._output_fbo, self.size
            colors: list[tuple[str, str]] = []
        else:
            colors = self._attachments(spec)
            if not colors:
                return
            fbo, size = self._framebuffer(spec, colors, None)
        scale = spec.get("scale")
        if isinstance(scale, list) and scale:
            s = float(scale[0])
            ox = float(scale[1]) if len(scale) > 1 else 0.0
            oy = float(scale[2]) if len(scale) > 2 else 0.0
            fbo.viewport = (int(ox * size[0]), int(oy * size[1]), max(1, int(s * size[0])), max(1, int(s * size[1])))
        else:
            fbo.viewport = (0, 0, size[0], size[1])
        fbo.use()
        state = self._apply_state(spec, cp, "fullscreen", colors, None, final=final)
        overlay, _ = pass_uniforms(frame, spec)
        self._uniforms(cp, frame, overlay)
        self._bind(index, cp, spec)
        import moderngl

        self._fullscreen_vao(state).render(moderngl.TRIANGLES, vertices=3)
        for name, side in colors:
            if self.targets.has(name):
                self._latest[name] = self.targets.side_of(name, side)
        if final:
            self._final_done = True

    def _run_compute(self, index: int, spec: dict, frame, gpu: dict) -> None:
        cp = self.programs.get(spec.get("program", ""))
        if cp is None or not cp.compute:
            return
        self._mipmaps(spec)
        overlay, _ = pass_uniforms(frame, spec)
        self._uniforms(cp, frame, overlay)
        self._bind(index, cp, spec)
        groups = spec.get("work_groups")
        if groups:
            x, y, z = (max(1, int(g)) for g in groups[:3])
        else:
            scale = spec.get("work_groups_render") or [1.0, 1.0]
            w, h = frame.shadow_size if spec.get("group") in ("shadow", "shadowcomp") else frame.size
            lx, ly, _lz = cp.local_size
            x = max(1, math.ceil(float(scale[0]) * w / lx))
            y = max(1, math.ceil(float(scale[1]) * h / ly))
            z = 1
        # Bound the dispatch: a hostile manifest must not hang the driver for minutes.
        x, y, z = min(x, 65535), min(y, 65535), min(z, 65535)
        cp.program.run(x, y, z)
        self.ctx.memory_barrier()

    _RUNNERS = {
        "clear": _run_clear,
        "copy": _run_copy,
        "geometry": _run_geometry,
        "fullscreen": _run_fullscreen,
        "compute": _run_compute,
    }


@dataclass(frozen=True, slots=True)
class _Span:
    first: int
    count: int
