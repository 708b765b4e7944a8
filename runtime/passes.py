"""Turn one manifest pass into GL work on a :class:`~enigma_runtime.pipeline.Pipeline`: one runner per pass kind.

Passes run in manifest order and dispatch on their ``kind`` through :data:`RUNNERS`:

* ``clear``: per-frame target clears;
* ``geometry``: one scene mesh (``geometry``), frustum-culled per region, with the pass's depth,
  cull and per-attachment blend state; the shadow group draws with the shadow matrices into
  ``shadowtex0`` and its ``shadowcolor`` attachments;
* ``fullscreen``: one triangle over the viewport; ``final`` draws into the RGBA8 output; with
  ``fullscreen="compute"`` (or ``auto`` on NVIDIA) an eligible pass runs as a compute dispatch
  instead (:mod:`enigma_runtime.lowering`);
* ``compute``: a dispatch sized by ``work_groups`` or ``work_groups_render``, then a memory barrier;
  a program whose ``shared`` arrays were moved to storage buffers (over the driver's shared-memory
  limit) gets a zeroed buffer of one slice per work group bound at each array's binding first;
* ``copy``: depth snapshots and the end-of-frame alt -> main copies.

Targets a pass lists under ``mipmaps`` get their mip chain just before it, on the side it reads,
with the target's ``mipmap_filter`` (:mod:`enigma_runtime.mipmaps`). Samplers and images are bound
by :mod:`enigma_runtime.binding`. :class:`FrameProgress` records what the passes of the frame did so
far (the side each target was last written on, whether the final pass ran).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import moderngl
import numpy as np

from . import mesh as meshing
from .binding import read_side
from .programs import CompiledProgram, RenderError
from .regions import camera_world_to_clip
from .state_cache import layout_for_geometry
from .uploads import FULLSCREEN_VERTEX_COUNT
from .uniforms import pass_uniforms, translation

__all__ = [
    "RUNNERS",
    "FrameProgress",
    "OutputImage",
    "apply_state",
    "apply_uniforms",
    "attachments",
    "framebuffer",
    "generate_mipmaps",
    "present_colortex0",
]


@dataclass
class FrameProgress:
    """What the passes of the frame being rendered have done so far.

    Attributes:
        latest: Target -> the side (``main``/``alt``) last written this frame.
        final_done: The final pass drew the output image.
        center_read: ``centerDepthSmooth`` was read this frame.
    """

    latest: dict[str, str] = field(default_factory=dict)
    final_done: bool = False
    center_read: bool = False


class OutputImage:
    """The RGBA8 image a frame ends in (the final pass's target), created on first use.

    Attributes:
        texture: The output texture, or None before the first use.
        framebuffer: Its framebuffer.
    """

    def __init__(self, ctx, size: tuple[int, int]) -> None:
        self.ctx = ctx
        self.size = size
        self.texture = None
        self.framebuffer = None

    def ensure(self):
        """The output texture, created (and cleared to opaque black) on first use."""
        if self.texture is None:
            self.texture = self.ctx.texture(self.size, 4)
            self.framebuffer = self.ctx.framebuffer(color_attachments=[self.texture])
            self.framebuffer.clear(0.0, 0.0, 0.0, 1.0)
        return self.texture

    def release(self) -> None:
        for obj in (self.framebuffer, self.texture):
            if obj is not None:
                obj.release()
        self.texture = self.framebuffer = None


def present_colortex0(pipe) -> None:
    """Copy ``colortex0`` into the output image (frames whose manifest has no final pass)."""
    pipe.output.ensure()
    if pipe.targets.has("colortex0"):
        side = pipe.progress.latest.get("colortex0", "main")
        fbo, size, _ = pipe.targets.framebuffer([("colortex0", side)], None)
        if size == pipe.size:
            pipe.ctx.copy_framebuffer(pipe.output.framebuffer, fbo)


# -- shared steps -------------------------------------------------------------------------------


def apply_uniforms(pipe, cp: CompiledProgram, frame, overlay: dict) -> None:
    """Write the frame's uniform values, with the pass's ``overlay`` on top, into ``cp``."""
    values = dict(frame.values)
    values.update(overlay)
    cp.writer.apply(values)
    for name in cp.writer.mismatched:
        pipe.warn_once(("uniform", cp.key, name), "EP437", None,
                       f"Program `{cp.key}` declares `{name}` with a type the runtime cannot convert to; it stays unset",
                       help="Declare it as Iris does")


def generate_mipmaps(pipe, spec: dict) -> None:
    """The mip chains of the targets pass ``spec`` lists under ``mipmaps``, on the sides it reads."""
    targets = pipe.manifest.get("targets") or {}
    for name in spec.get("mipmaps") or []:
        if pipe.targets.has(name):
            target = pipe.targets.specs[name]
            texture = pipe.targets.texture(name, read_side(name, spec, pipe.progress.latest))
            mip_filter = str((targets.get(name) or {}).get("mipmap_filter", "box"))
            pipe.mipmaps.generate(texture, target.layout, mip_filter, target.nearest)


def apply_state(pipe, spec: dict, cp: CompiledProgram, layout: str, colors: list[tuple[str, str]],
                depth: str | None, final: bool = False):
    """Look up the pass's cached state (:mod:`enigma_runtime.state_cache`), set it, and return it."""
    targets = pipe.targets
    formats = ["RGBA8"] if final else [
        targets.specs[n].layout.name if targets.has(n) else "RGBA8" for n, _side in colors]
    depth_format = targets.specs[depth].layout.name if depth is not None else None
    state = pipe.state_cache.state(cp.key, cp.program, layout, spec, formats, depth_format)
    if not state.apply(pipe.ctx, pipe.indexed):
        pipe.warn_once(("indexed", spec.get("id")), "EP441", None,
                       f"Pass `{spec.get('id')}` blends its attachments differently, but this driver "
                       "offers no per-buffer blend state; every attachment blends like the first")
    return state


def attachments(pipe, spec: dict) -> list[tuple[str, str]]:
    """``(target, side)`` of the pass's colour attachments in slot order (missing targets reported)."""
    out = []
    for a in sorted(spec.get("attachments") or [], key=lambda a: a.get("slot", 0)):
        name = a.get("target", "")
        if not pipe.targets.has(name):
            pipe.warn_once(("attach", spec.get("id"), name), "EP442", None,
                           f"Pass `{spec.get('id')}` writes `{name}`, which the manifest does not allocate; "
                           "its output is dropped")
        out.append((name, a.get("side", "main")))
    return out


def framebuffer(pipe, spec: dict, colors: list[tuple[str, str]], depth: str | None):
    """The framebuffer and size of a pass's attachments (outputs of another size reported, dropped)."""
    fbo, size, substituted = pipe.targets.framebuffer(colors, depth, pipe.size)
    for name in substituted:
        if pipe.targets.has(name):
            pipe.warn_once(("size", spec.get("id"), name), "EP434", None,
                           f"Pass `{spec.get('id')}` writes `{name}` at a different size from its other "
                           "attachments; that output is dropped",
                           help="Give every buffer a pass writes the same `size.buffer` setting")
    return fbo, size


def _mark_written(pipe, colors: list[tuple[str, str]]) -> None:
    for name, side in colors:
        if pipe.targets.has(name):
            pipe.progress.latest[name] = pipe.targets.side_of(name, side)


# -- clear and copy -------------------------------------------------------------------------------


def run_clear(pipe, index: int, spec: dict, frame, gpu: dict) -> None:
    if pipe.draw_mode(index) == "none":
        return
    # Observers (target dumps, NaN watch) read sides between passes: they see every clear.
    skip = () if pipe.observers else pipe.clear_plan.skipped
    pipe.counters.clears_skipped = pipe.targets.clear_frame(skip)


def run_copy(pipe, index: int, spec: dict, frame, gpu: dict) -> None:
    targets = pipe.targets
    latest = pipe.progress.latest
    copy = spec.get("copy")
    if pipe.draw_mode(index) == "none":
        # A rehearsal (Pipeline.rehearse): the sides the copies leave current, no copying.
        for c in spec.get("copies") or []:
            target = c.get("target", "")
            if targets.has(target):
                latest[target] = targets.side_of(target, c.get("to", "main"))
        return
    if isinstance(copy, dict):
        src, dst = copy.get("from", ""), copy.get("to", "")
        if targets.has(src) and targets.has(dst):
            if targets.specs[src].layout.depth and targets.specs[dst].layout.depth:
                targets.copy_depth(src, dst)
            else:
                dst_fbo = targets.framebuffer([(dst, "main")], None)[0]
                src_fbo = targets.framebuffer([(src, latest.get(src, "main"))], None)[0]
                pipe.ctx.copy_framebuffer(dst_fbo, src_fbo)
    for c in spec.get("copies") or []:
        target = c.get("target", "")
        if targets.has(target):
            targets.copy_color(target, c.get("from", "alt"), c.get("to", "main"))
            latest[target] = targets.side_of(target, c.get("to", "main"))


# -- geometry ---------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Span:
    first: int
    count: int


def _merge_regions(regions) -> list[tuple[int, int]]:
    spans = sorted((int(r.first), int(r.count)) for r in regions if int(r.count) > 0)
    merged: list[list[int]] = []
    for first, count in spans:
        if merged and merged[-1][0] + merged[-1][1] == first:
            merged[-1][1] += count
        else:
            merged.append([first, count])
    return [(f, c) for f, c in merged]


def _visible(mesh, world_to_clip):
    regions = getattr(mesh, "regions", None)
    if regions is None:
        count = len(getattr(mesh, "indices", ()))
        return [_Span(0, count)]
    # Looked up on the module at every draw, so a replacement there (tests count the calls) applies.
    return meshing.visible_regions(mesh, world_to_clip.astype(np.float32))


def _cull_matrix(pipe, spec: dict, mesh, world_to_clip):
    """The matrix a geometry pass culls with: ``pipe.cull_camera``'s for terrain when set."""
    terrain = str(spec.get("geometry", "")).startswith("terrain")
    if pipe.cull_camera is None or spec.get("group") == "shadow" or not terrain:
        return world_to_clip
    origin = np.asarray(getattr(mesh, "origin", (0.0, 0.0, 0.0)), np.float64)
    return camera_world_to_clip(pipe.cull_camera, pipe.size[0] / pipe.size[1]) @ translation(origin)


def run_geometry(pipe, index: int, spec: dict, frame, gpu: dict) -> str | None:
    """Draw a geometry pass; returns why it drew nothing (the pass is then skipped), or None."""
    cp = pipe.programs.get(spec.get("program", ""))
    mesh = gpu.get(spec.get("geometry", ""))
    if cp is None:
        return "its program did not compile"
    if mesh is None:
        return f"no `{spec.get('geometry', '')}` geometry in the scene"
    shadow = spec.get("group") == "shadow"
    depth = "shadowtex0" if shadow else "depthtex0"
    depth = depth if pipe.targets.has(depth) else None
    colors = attachments(pipe, spec)
    if not colors and depth is None:
        return "it writes no target"
    generate_mipmaps(pipe, spec)
    overlay, world_to_clip = pass_uniforms(frame, spec, getattr(mesh.mesh, "origin", None))
    cull = _cull_matrix(pipe, spec, mesh.mesh, world_to_clip)
    visible = list(_visible(mesh.mesh, cull))
    spans = _merge_regions(visible)
    regions = getattr(mesh.mesh, "regions", None)
    if regions is not None:
        drawn = sum(1 for r in visible if int(r.count) > 0)
        pipe.counters.regions_drawn += drawn
        pipe.counters.regions_culled += sum(1 for r in regions if int(r.count) > 0) - drawn
    if not spans:
        # Nothing in view: no state, no framebuffer, no draw. The side still counts as this
        # pass's for later reads, as it would after drawing nothing.
        _mark_written(pipe, colors)
        return "nothing of it in view"
    fbo, size = framebuffer(pipe, spec, colors, depth)
    mode = pipe.draw_mode(index)
    fbo.viewport = (0, 0, 1, 1) if mode == "probe" else (0, 0, size[0], size[1])
    fbo.depth_mask = bool((spec.get("depth") or {}).get("write", False))
    fbo.use()
    layout = pipe.state_cache.layouts.matching(layout_for_geometry(spec.get("geometry")), mesh.fields,
                                               mesh.stride)
    state = apply_state(pipe, spec, cp, layout.name, colors, depth)
    apply_uniforms(pipe, cp, frame, overlay)
    pipe.binder.bind(index, cp, spec, pipe.progress.latest)
    vao = state.vertex_array(mesh.vbo, mesh.ibo, owner=mesh)
    primitive = moderngl.PATCHES if cp.patches else moderngl.TRIANGLES
    if mode != "none":
        for first, count in spans:
            vao.render(primitive, vertices=count, first=first)
        pipe.counters.draws += len(spans)
    _mark_written(pipe, colors)
    fbo.depth_mask = True
    return None


# -- fullscreen and compute ---------------------------------------------------------------------------


def _read_center_depth(pipe, frame) -> None:
    """``centerDepthSmooth``: the depth at the screen centre once the opaque world is drawn."""
    pipe.progress.center_read = True
    if not pipe.targets.has("depthtex0"):
        return
    if not any("centerDepthSmooth" in cp.writer.uniforms for cp in pipe.programs.values()):
        return
    tex = pipe.targets.texture("depthtex0")
    fbo = pipe.targets.depth_framebuffer("depthtex0")
    w, h = tex.size
    raw = fbo.read(viewport=(w // 2, h // 2, 1, 1), attachment=-1, dtype="f4")
    depth = float(np.frombuffer(raw, np.float32)[0])
    half_life = float((pipe.manifest.get("settings") or {}).get("centerDepthHalflife", 1.0) or 0.0)
    prev = pipe.state.center_depth
    if prev is None or half_life <= 0:
        value = depth
    else:
        value = depth + (prev - depth) * 0.5 ** (pipe.state.frame_time / half_life)
    pipe.state.center_depth = value
    frame.values["centerDepthSmooth"] = value


def run_fullscreen(pipe, index: int, spec: dict, frame, gpu: dict) -> None:
    cp = pipe.programs.get(spec.get("program", ""))
    if cp is None:
        return
    if not pipe.progress.center_read and spec.get("group") in ("deferred", "composite", "final"):
        _read_center_depth(pipe, frame)
    generate_mipmaps(pipe, spec)
    if pipe.lowering is not None and pipe.lowering.run(pipe, index, spec, frame):
        return
    final = spec.get("group") == "final"
    if final:
        pipe.output.ensure()
        fbo, size = pipe.output.framebuffer, pipe.size
        colors: list[tuple[str, str]] = []
    else:
        colors = attachments(pipe, spec)
        if not colors:
            return
        fbo, size = framebuffer(pipe, spec, colors, None)
    scale = spec.get("scale")
    if isinstance(scale, list) and scale:
        s = float(scale[0])
        ox = float(scale[1]) if len(scale) > 1 else 0.0
        oy = float(scale[2]) if len(scale) > 2 else 0.0
        fbo.viewport = (int(ox * size[0]), int(oy * size[1]), max(1, int(s * size[0])), max(1, int(s * size[1])))
    else:
        fbo.viewport = (0, 0, size[0], size[1])
    mode = pipe.draw_mode(index)
    if mode == "probe":
        fbo.viewport = (0, 0, 1, 1)
    fbo.use()
    state = apply_state(pipe, spec, cp, "fullscreen", colors, None, final=final)
    overlay, _ = pass_uniforms(frame, spec)
    apply_uniforms(pipe, cp, frame, overlay)
    pipe.binder.bind(index, cp, spec, pipe.progress.latest)
    if mode != "none":
        vao = state.vertex_array(pipe.resources.fullscreen_buffer())
        vao.render(moderngl.TRIANGLES, vertices=FULLSCREEN_VERTEX_COUNT)
    _mark_written(pipe, colors)
    if final:
        pipe.progress.final_done = True


def run_compute(pipe, index: int, spec: dict, frame, gpu: dict) -> None:
    cp = pipe.programs.get(spec.get("program", ""))
    if cp is None or not cp.compute:
        return
    generate_mipmaps(pipe, spec)
    overlay, _ = pass_uniforms(frame, spec)
    apply_uniforms(pipe, cp, frame, overlay)
    pipe.binder.bind(index, cp, spec, pipe.progress.latest)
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
    mode = pipe.draw_mode(index)
    if mode == "none":
        return
    if mode == "probe":
        x = y = z = 1
    if cp.shared is not None:
        _bind_shared(pipe, spec, cp, x * y * z)
    cp.program.run(x, y, z)
    pipe.ctx.memory_barrier()
    if cp.shared is not None:
        pipe.resources.restore_bindings(a.binding for a in cp.shared.arrays)


def _bind_shared(pipe, spec: dict, cp: CompiledProgram, groups: int) -> None:
    """Bind the storage buffers of ``cp``'s moved shared arrays for ``groups`` work groups."""
    largest = max(a.slice_bytes for a in cp.shared.arrays) * groups
    limit = int(pipe.ctx.info.get("GL_MAX_SHADER_STORAGE_BLOCK_SIZE") or 1 << 27)
    if largest > limit:
        names = ", ".join(f"`{a.name}`" for a in cp.shared.arrays)
        raise RenderError(
            f"Pass `{spec.get('id')}` runs {groups} work groups of `{cp.key}`, whose shared arrays {names} "
            f"do not fit this driver's shared memory ({cp.shared.limit} bytes); their storage buffer would "
            f"be {largest} bytes, over the driver's {limit}")
    pipe.resources.bind_shared(cp.key, cp.shared, groups)


#: Pass kind -> ``runner(pipeline, index, spec, frame, gpu_meshes)``; other kinds are skipped.
RUNNERS = {
    "clear": run_clear,
    "copy": run_copy,
    "geometry": run_geometry,
    "fullscreen": run_fullscreen,
    "compute": run_compute,
}
