"""Turn the manifest's ``targets`` plan into GPU textures and framebuffers, created on first use.

Only what the manifest lists is ever allocated: ``colortexN`` (a main texture, plus an alt texture
when the flip schedule needs one), ``depthtex0..2``, ``shadowtex0/1`` and ``shadowcolorN`` at the
shadow-map resolution, and ``noisetex``. A texture is cleared to its clear colour when it is created,
which is Iris's "full clear" of the first frame; :meth:`RenderTargets.clear_frame` does the per-frame
clears.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np
from enigma_pack.core.diagnostics import Diagnostic, Diagnostics
from enigma_pack.core.limits import limit, raise_hint

from .context import ImageCopy, TexClear
from .formats import TextureLayout, renderable_layout
from .mipmaps import image_format
from .programs import PipelineError

__all__ = [
    "CLEAR_METHODS",
    "RenderTargets",
    "TargetSpec",
    "clear_method_for",
    "noise_texture_data",
    "parse_size",
    "target_specs",
]

#: Ways a per-frame clear is issued (``RenderTargets.clear_method``, ``Pipeline.from_manifest(clear=...)``).
CLEAR_METHODS = ("auto", "framebuffer", "teximage", "compute")


def clear_method_for(ctx, requested: str = "auto") -> str:
    """The clear method for a driver; ``auto`` picks from measurements (``bench --clear``,
    `benchmarks/bench_clear.py`): ``teximage`` on llvmpipe, where ``glClearTexImage`` cleared
    EnigmaDefault's targets in 6–8 ms a frame against 10–18 ms through framebuffers (each
    framebuffer switch flushes its binned scene), ``framebuffer`` elsewhere."""
    if requested not in CLEAR_METHODS:
        raise ValueError(f"clear must be one of {', '.join(CLEAR_METHODS)}, not {requested!r}")
    if requested != "auto":
        return requested
    renderer = str((getattr(ctx, "info", None) or {}).get("GL_RENDERER", "")).lower()
    return "teximage" if "llvmpipe" in renderer else "framebuffer"

_DEPTH_KINDS = ("depthtex", "shadowtex")
_NUMPY_INT = {"i1": np.int8, "u1": np.uint8, "i2": np.int16, "u2": np.uint16, "i4": np.int32, "u4": np.uint32}


@dataclass(frozen=True, slots=True)
class TargetSpec:
    """One render target of the manifest, with its size resolved for the current screen.

    Attributes:
        name: ``colortex3``, ``depthtex0``, ``shadowcolor1``, ``noisetex``.
        kind: ``colortex``, ``depthtex``, ``shadowtex``, ``shadowcolor`` or ``noisetex``.
        index: The number in the name (0 for ``noisetex``).
        layout: Texture layout of the format (padding already decided).
        size: Width and height in texels.
        alt: The target has an alt texture (ping-pong).
        clear: Cleared every frame.
        clear_color: RGBA clear colour, or ``"fog"`` (the fog colour with alpha 1).
        compare: Depth comparison sampling (``shadowHardwareFiltering``).
        nearest: Sampled with nearest filtering.
    """

    name: str
    kind: str
    index: int
    layout: TextureLayout
    size: tuple[int, int]
    alt: bool = False
    clear: bool = True
    clear_color: tuple[float, float, float, float] | str = (0.0, 0.0, 0.0, 0.0)
    compare: bool = False
    nearest: bool = False


def parse_size(spec, screen: tuple[int, int]) -> tuple[int, int]:
    """Resolve a manifest size (``["1.0", "1.0"]`` relative, ``["192", "108"]`` absolute).

    Iris reads ``size.buffer.colortexN`` values with a decimal point as a fraction of the screen and
    whole numbers as texels.

    Examples:
        >>> parse_size(["0.5", "0.25"], (320, 180))
        (160, 45)
        >>> parse_size(["192", "108"], (320, 180))
        (192, 108)
        >>> parse_size(None, (64, 36))
        (64, 36)
    """
    if not spec:
        return screen
    out = []
    for text, full in zip(spec, screen):
        text = str(text).strip()
        try:
            value = float(text)
        except ValueError:
            value = 1.0
            text = "1.0"
        if "." in text or "e" in text.lower():
            out.append(max(1, int(round(value * full))))
        else:
            out.append(max(1, int(value)))
    return out[0], out[1]


def _clear_color(spec: dict, kind: str):
    cc = spec.get("clear_color")
    if cc == "fog":
        return "fog"
    if isinstance(cc, (list, tuple)) and len(cc) == 4:
        return tuple(float(x) for x in cc)
    return (1.0, 1.0, 1.0, 1.0) if kind == "shadowcolor" else (0.0, 0.0, 0.0, 0.0)


def target_specs(ctx, manifest: dict, screen: tuple[int, int]) -> dict[str, TargetSpec]:
    """Resolve every manifest target into a :class:`TargetSpec` for a screen size."""
    shadow = manifest.get("shadow", {}) or {}
    settings = manifest.get("settings", {}) or {}
    shadow_res = int(shadow.get("shadowMapResolution", 1024) or 1024)
    shadow_res = max(1, min(shadow_res, 16384))
    noise_res = max(1, min(int(settings.get("noiseTextureResolution", 256) or 256), 4096))
    out: dict[str, TargetSpec] = {}
    for name, t in sorted((manifest.get("targets") or {}).items()):
        kind = t.get("kind", "")
        index = int(t.get("index", 0))
        fmt = t.get("format", "DEPTH_COMPONENT24" if kind in _DEPTH_KINDS else "RGBA8")
        layout = renderable_layout(ctx, fmt)
        if kind in ("colortex", "depthtex"):
            size = parse_size(t.get("size"), screen)
        elif kind in ("shadowtex", "shadowcolor"):
            size = (shadow_res, shadow_res)
        elif kind == "noisetex":
            size = (noise_res, noise_res)
        else:
            continue
        compare = False
        if kind == "shadowtex":
            compare = bool(shadow.get(f"shadowHardwareFiltering{index}", shadow.get("shadowHardwareFiltering", False)))
        out[name] = TargetSpec(
            name=name,
            kind=kind,
            index=index,
            layout=layout,
            size=size,
            alt=bool(t.get("alt", False)) and kind == "colortex",
            clear=bool(t.get("clear", True)),
            clear_color=_clear_color(t, kind),
            compare=compare,
            nearest=bool(t.get("nearest", False)) or layout.integer,
        )
    return out


def noise_texture_data(size: int, seed: int = 0) -> np.ndarray:
    """Deterministic RGBA8 white noise for the generated ``noisetex`` (top row first).

    Examples:
        >>> a = noise_texture_data(4); b = noise_texture_data(4)
        >>> a.shape, a.dtype.name, bool((a == b).all())
        ((4, 4, 4), 'uint8', True)
    """
    rng = np.random.default_rng(seed)
    return rng.integers(0, 256, size=(size, size, 4), dtype=np.uint8)


_DEPTH_COPY_VS = """#version 330 core
void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    gl_Position = vec4(p, 0.0, 1.0);
}
"""
_DEPTH_COPY_FS = """#version 330 core
uniform sampler2D source;
void main() {
    gl_FragDepth = texelFetch(source, ivec2(gl_FragCoord.xy), 0).r;
}
"""


class TargetMemoryError(PipelineError):
    """Creating a target would take the render targets past their GPU memory ceiling
    (``ENIGMA_PACK_MAX_TARGETS_MB``, :mod:`enigma_pack.core.limits`)."""

    code = "EP450"

    def diagnostics(self) -> list[Diagnostic]:
        diags = Diagnostics()
        diags.emit(self.code, None, str(self), help=raise_hint("target_bytes"))
        return diags.sorted()


def _texture_bytes(spec: TargetSpec) -> int:
    """GPU bytes one side of a target takes (depth counted as 4 bytes a texel)."""
    return spec.size[0] * spec.size[1] * (4 if spec.layout.depth else spec.layout.texel_bytes)


class RenderTargets:
    """The render-target pool of one pipeline: textures, framebuffers, clears and copies.

    Textures are created on first request from their :class:`TargetSpec`; a target the manifest
    does not list is never created (callers check :meth:`has`).
    """

    def __init__(self, ctx, specs: dict[str, TargetSpec]) -> None:
        self.ctx = ctx
        self.specs = specs
        self.fog_color: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self._textures: dict[tuple[str, str], object] = {}
        self._framebuffers: dict[tuple, object] = {}
        self._scratch: dict[tuple[int, int], object] = {}
        self._mipmapped: set[tuple[str, str]] = set()
        self._depth_copy = None
        self._image_copy: ImageCopy | None = None  # made on the first depth copy
        # How per-frame clears are issued: "framebuffer" (glClear on an FBO) or "teximage"
        # (glClearTexImage, no framebuffer); see CLEAR_METHODS and clear_method_for.
        self.clear_method = "framebuffer"
        self._tex_clear: TexClear | None = None
        self._clear_programs: dict[str, object] = {}  # image format qualifier -> compute clear
        self.noise_data = None  # set by the pipeline to override the generated noise
        self.bytes_allocated = 0  # GPU bytes of the target textures created (the targets' ceiling)

    # -- allocation ---------------------------------------------------------------------------

    def has(self, name: str) -> bool:
        return name in self.specs

    def side_of(self, name: str, side: str | None) -> str:
        """The side actually used: targets without an alt texture read and write main."""
        spec = self.specs.get(name)
        if spec is None or not spec.alt or side != "alt":
            return "main"
        return "alt"

    def texture(self, name: str, side: str | None = "main"):
        """The texture of target ``name`` on ``side``, created (and cleared) on first use.

        Raises:
            KeyError: ``name`` is not a target of the manifest.
        """
        side = self.side_of(name, side)
        key = (name, side)
        tex = self._textures.get(key)
        if tex is None:
            tex = self._create(self.specs[name], side)
            self._textures[key] = tex
        return tex

    def _create(self, spec: TargetSpec, side: str):
        ctx = self.ctx
        lay = spec.layout
        need = _texture_bytes(spec)
        ceiling = limit("target_bytes")
        if self.bytes_allocated + need > ceiling:
            raise TargetMemoryError(
                f"Target `{spec.name}` ({spec.size[0]}x{spec.size[1]}, {need / 2**20:.0f} MiB) would take the "
                f"render targets to {(self.bytes_allocated + need) / 2**20:.0f} MiB, over the ceiling of "
                f"{ceiling / 2**20:.0f} MiB")
        self.bytes_allocated += need
        if lay.depth:
            tex = ctx.depth_texture(spec.size)
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR) if spec.compare else (moderngl.NEAREST, moderngl.NEAREST)
            # moderngl creates depth textures with comparison on ("<="); a plain sampler2D read of
            # such a texture is undefined (llvmpipe returns 0), so switch it off unless asked for.
            tex.compare_func = "<=" if spec.compare else ""
        elif spec.kind == "noisetex":
            data = self.noise_data if self.noise_data is not None else noise_texture_data(spec.size[0])
            # Upload top row first, as Minecraft uploads images: v = 0 is the image's first row.
            tex = ctx.texture((data.shape[1], data.shape[0]), 4, np.ascontiguousarray(data).tobytes())
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            return tex
        else:
            tex = ctx.texture(spec.size, lay.components, dtype=lay.dtype, internal_format=lay.internal_format)
            f = moderngl.NEAREST if spec.nearest else moderngl.LINEAR
            tex.filter = (f, f)
        tex.repeat_x = False
        tex.repeat_y = False
        self._clear_texture(spec, tex, force=True)
        return tex

    def allocated_sides(self) -> list[tuple[tuple[str, str], object]]:
        """``((target, side), texture)`` for every texture created so far."""
        return list(self._textures.items())

    def allocated(self) -> dict[str, object]:
        """Every texture created so far: ``colortex0.main``, ``colortex0.alt``, ``depthtex0``, ..."""
        out = {}
        for (name, side), tex in sorted(self._textures.items()):
            spec = self.specs[name]
            out[f"{name}.{side}" if spec.kind == "colortex" else name] = tex
        return out

    # -- clears -----------------------------------------------------------------------------

    def _color_of(self, spec: TargetSpec) -> tuple[float, float, float, float]:
        if spec.clear_color == "fog":
            r, g, b = self.fog_color
            return (r, g, b, 1.0)
        return spec.clear_color  # type: ignore[return-value]

    def _clear_texture(self, spec: TargetSpec, tex, force: bool = False) -> None:
        if not (spec.clear or force) or spec.kind == "noisetex":
            return
        if self.clear_method == "teximage" and not force:
            if self._tex_clear is None:
                self._tex_clear = TexClear()
            if self._tex_clear.available:
                if spec.layout.depth:
                    self._tex_clear.depth(tex.glo, 1.0)
                else:
                    kind = spec.layout.dtype[0] if spec.layout.integer else None
                    self._tex_clear.color(tex.glo, self._color_of(spec), kind)
                return
        if self.clear_method == "compute" and not force and not spec.layout.depth and self._compute_clear(spec, tex):
            return
        if spec.layout.depth:
            fbo = self._fbo_for((), tex)
            fbo.depth_mask = True
            fbo.clear(depth=1.0)
            return
        color = self._color_of(spec)
        if spec.layout.integer:
            # glClear converts the colour to float, undefined for integer attachments: write texels.
            w, h = spec.size
            data = np.empty((h, w, spec.layout.components), _NUMPY_INT[spec.layout.dtype])
            data[...] = np.asarray(color[: spec.layout.components])
            tex.write(data.tobytes())
            return
        self._fbo_for((tex,), None).clear(*color)

    def _compute_clear(self, spec: TargetSpec, tex) -> bool:
        """Clear with a compute dispatch storing the colour (8×8 groups); False where the format
        is not an image format (then the framebuffer clear runs)."""
        fmt = image_format(spec.layout)
        if fmt is None:
            return False
        programs = self._clear_programs
        prog = programs.get(fmt.qualifier)
        if prog is None:
            vec = {"float": "vec4", "int": "ivec4", "uint": "uvec4"}[fmt.kind]
            prog = self.ctx.compute_shader(
                "#version 430\nlayout(local_size_x = 8, local_size_y = 8) in;\n"
                f"layout({fmt.qualifier}, binding = 0) writeonly uniform {fmt.image_type} target;\n"
                "uniform vec4 value;\n"
                "void main() {\n"
                "    ivec2 p = ivec2(gl_GlobalInvocationID.xy);\n"
                f"    if (all(lessThan(p, imageSize(target)))) imageStore(target, p, {vec}(value));\n"
                "}\n")
            programs[fmt.qualifier] = prog
        prog["value"].value = tuple(float(v) for v in self._color_of(spec))
        tex.bind_to_image(0, read=False, write=True, format=fmt.gl_enum)
        w, h = spec.size
        prog.run((w + 7) // 8, (h + 7) // 8, 1)
        self.ctx.memory_barrier()
        return True

    def clear_frame(self, skip=()) -> None:
        """Per-frame clears: every created target whose ``clear`` is set, main and alt sides,
        except the ``(target, side)`` pairs in ``skip`` (:func:`enigma_runtime.clears.plan_clears`);
        returns how many created sides were skipped."""
        skipped = 0
        for (name, side), tex in self._textures.items():
            spec = self.specs[name]
            if not spec.clear:
                continue
            if (name, side) in skip:
                skipped += 1
            else:
                self._clear_texture(spec, tex)
        return skipped

    # -- framebuffers -------------------------------------------------------------------------

    def _fbo_for(self, colors: tuple, depth):
        key = (tuple(id(c) for c in colors), id(depth) if depth is not None else None)
        entry = self._framebuffers.get(key)
        if entry is None:
            fbo = self.ctx.framebuffer(color_attachments=list(colors), depth_attachment=depth)
            # The textures ride along so their ids (the key) cannot be reused while cached.
            entry = (fbo, colors, depth)
            self._framebuffers[key] = entry
        return entry[0]

    def scratch(self, size: tuple[int, int]):
        """A throwaway RGBA8 attachment of ``size`` (not a target; never sampled)."""
        tex = self._scratch.get(size)
        if tex is None:
            tex = self.ctx.texture(size, 4)
            self._scratch[size] = tex
        return tex

    def framebuffer(self, colors: list[tuple[str, str]], depth: str | None, default_size: tuple[int, int] | None = None):
        """A framebuffer writing ``colors`` (name, side) in slot order, with an optional depth target.

        A framebuffer's attachments must match in size, so an attachment whose size differs from the
        reference (the depth target, else the first known colour target, else ``default_size``) and
        a name that is not a target are replaced by scratch textures.

        Returns:
            ``(framebuffer, size, substituted)`` where ``substituted`` lists the names replaced.
        """
        depth_tex = self.texture(depth) if depth is not None else None
        textures = [self.texture(n, s) if self.has(n) else None for n, s in colors]
        ref = depth_tex.size if depth_tex is not None else next((t.size for t in textures if t is not None), None)
        ref = ref or default_size or (1, 1)
        substituted = []
        for i, tex in enumerate(textures):
            if tex is None or tex.size != ref:
                substituted.append(colors[i][0])
                textures[i] = self.scratch(ref)
        return self._fbo_for(tuple(textures), depth_tex), ref, substituted

    def depth_framebuffer(self, name: str):
        """A framebuffer with only the depth target ``name`` attached (for reads and clears)."""
        return self._fbo_for((), self.texture(name))

    # -- mipmaps and copies -------------------------------------------------------------------

    def generate_mipmaps(self, name: str, side: str) -> None:
        """glGenerateMipmap on a target side, with mipmapped minification until :meth:`reset_filters`."""
        tex = self.texture(name, side)
        spec = self.specs[name]
        tex.build_mipmaps()
        if spec.nearest:
            tex.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
        else:
            tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        self._mipmapped.add((name, self.side_of(name, side)))

    def reset_filters(self) -> None:
        """Back to plain filtering at the end of a frame, as Iris's final pass does."""
        for name, side in self._mipmapped:
            tex = self._textures.get((name, side))
            if tex is not None:
                f = moderngl.NEAREST if self.specs[name].nearest else moderngl.LINEAR
                tex.filter = (f, f)
        self._mipmapped.clear()

    def copy_color(self, name: str, src_side: str, dst_side: str) -> None:
        """Copy one colour target side onto the other (end-of-frame alt -> main)."""
        src = self.texture(name, src_side)
        dst = self.texture(name, dst_side)
        if src is dst:
            return
        self.ctx.copy_framebuffer(self._fbo_for((dst,), None), self._fbo_for((src,), None))

    def copy_depth(self, src_name: str, dst_name: str) -> None:
        """Copy a depth target into another of the same size (depth snapshots).

        Uses ``glCopyImageSubData`` (exact); where that entry point is missing, the depth is redrawn
        through a fragment shader writing ``gl_FragDepth`` (moderngl's framebuffer copy moves
        colour only), which may round the last bit of 24-bit depth.
        """
        ctx = self.ctx
        src = self.texture(src_name)
        dst = self.texture(dst_name)
        if self._image_copy is None:
            self._image_copy = ImageCopy()
        if self._image_copy.available and src.size == dst.size:
            # Bit-exact (a redraw through gl_FragDepth rounds 24-bit depth on Mesa).
            self._image_copy.copy_2d(src.glo, dst.glo, src.size[0], src.size[1])
            return
        if self._depth_copy is None:
            prog = ctx.program(vertex_shader=_DEPTH_COPY_VS, fragment_shader=_DEPTH_COPY_FS)
            self._depth_copy = (prog, ctx.vertex_array(prog, []))
        prog, vao = self._depth_copy
        fbo = self._fbo_for((), dst)
        compare = src.compare_func
        if compare:
            src.compare_func = ""
        fbo.use()
        fbo.depth_mask = True
        ctx.enable_only(moderngl.DEPTH_TEST)
        ctx.depth_func = "1"
        src.use(location=0)
        if "source" in prog:
            prog["source"].value = 0
        vao.render(moderngl.TRIANGLES, vertices=3)
        if compare:
            src.compare_func = compare

    def reset(self, names=None) -> None:
        """Free the textures of the targets ``names`` (every target when None), both sides, and the
        framebuffers holding them: the next use creates them again, with one mip level, as before a
        pipeline's first frame (:meth:`Pipeline.rehearse`)."""
        keys = [k for k in self._textures if names is None or k[0] in names]
        gone = {id(self._textures[k]) for k in keys}
        for key, (fbo, colors, depth) in list(self._framebuffers.items()):
            if any(id(t) in gone for t in colors) or (depth is not None and id(depth) in gone):
                fbo.release()
                del self._framebuffers[key]
        for key in keys:
            self.bytes_allocated -= _texture_bytes(self.specs[key[0]])
            self._textures.pop(key).release()
            self._mipmapped.discard(key)

    def release(self) -> None:
        for fbo, _c, _d in self._framebuffers.values():
            fbo.release()
        for tex in list(self._textures.values()) + list(self._scratch.values()):
            tex.release()
        if self._depth_copy is not None:
            self._depth_copy[1].release()
            self._depth_copy[0].release()
        for prog in self._clear_programs.values():
            prog.release()
        self._clear_programs.clear()
        self._framebuffers.clear()
        self._textures.clear()
        self._scratch.clear()
