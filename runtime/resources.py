"""Turn the manifest's textures, images and buffers (besides render targets) into GPU objects, made on first use.

:class:`Resources` owns, per pipeline:

* the block atlas (``gtexture``/``texture``/``tex`` of geometry passes), mipmapped and sampled
  nearest, from :func:`enigma_runtime.atlas.block_atlas` unless the caller gives one;
* small generated textures: the lightmap (recomputed every frame from the time of day and rain),
  flat normals and specular maps, and one dummy per sampler type for samplers nothing feeds;
* custom textures (``texture.<stage>.<name>`` in ``shaders.properties``): PNG files, raw files of a
  declared size, format and pixel type, and the ``lightmap``/``atlas`` resources; an unreadable
  texture is reported once (EP435/EP436) and the sampler reads black;
* custom images (``image.<name>``): 2D or 3D, sized in texels or relative to the frame, zeroed when
  created and, with ``clear=true``, at the start of every frame;
* shader storage buffers (``bufferObject.<index>``): created zeroed once; their contents persist
  across frames, as in Iris;
* the storage buffers that hold a compute program's ``shared`` arrays moved out of shared memory
  (:mod:`enigma_pack.core.glsl.shared`): one per program and binding, a slice per work group,
  zeroed before every dispatch (shared memory starts undefined; zero keeps frames reproducible);
* the vertex buffer of the fullscreen triangle.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

import moderngl
import numpy as np
from PIL import Image, UnidentifiedImageError

from enigma_pack.core.diagnostics import Span
from enigma_pack.core.formats import FORMATS, canonical_format
from enigma_pack.core.glsl.shared import SharedSpill
from enigma_pack.core.limits import limit, raise_hint
from enigma_pack.core.vocabulary import BUFFER_ALIASES

from .atlas import block_atlas, mip_chain
from .context import TexLevels
from .formats import layout_for
from .uniforms import celestial, daylight
from .uploads import fullscreen_vertices

__all__ = ["CustomTexture", "Resources", "lightmap_data"]

_RAW_TYPES = {"UNSIGNED_BYTE": ("u1", 1), "BYTE": ("i1", 1), "UNSIGNED_SHORT": ("u2", 2), "SHORT": ("i2", 2),
              "UNSIGNED_INT": ("u4", 4), "INT": ("i4", 4), "HALF_FLOAT": ("f2", 2), "FLOAT": ("f4", 4)}
_RAW_COMPONENTS = {"RED": 1, "R": 1, "RG": 2, "RGB": 3, "RGBA": 4, "BGR": 3, "BGRA": 4,
                   "RED_INTEGER": 1, "RG_INTEGER": 2, "RGB_INTEGER": 3, "RGBA_INTEGER": 4}

#: ``warn(key, code, span, message, help=None)``: report once per key (``Pipeline.warn_once``).
Warn = Callable[..., None]


@dataclass
class CustomTexture:
    """A custom texture as uploaded, and whether it overrides a colour buffer."""

    name: str
    texture: object
    dims: int  # 2 or 3
    is_colortex: bool


def lightmap_data(daylight: float) -> np.ndarray:
    """The 16 x 16 RGBA8 lightmap at a daylight level (0 night .. 1 noon)."""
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


class Resources:
    """The textures, images and buffers of one pipeline besides its render targets.

    Attributes:
        atlas: The block atlas texture, or None until a program samples it (or one is given).
        atlas_size: Its ``(width, height)`` in texels, ``(0, 0)`` before.
        image_samplers: Sampler name -> texture of the custom images that declare a sampler.
    """

    def __init__(self, ctx, manifest: dict, root: Path, size: tuple[int, int], warn: Warn) -> None:
        self.ctx = ctx
        self.manifest = manifest
        self.root = Path(root)
        self.size = size
        self._warn = warn
        self.atlas = None
        self.atlas_size = (0, 0)
        self._aux: dict[str, object] = {}
        self._custom: dict[tuple[str, str], CustomTexture | None] = {}
        # Custom images (`image.<name>`): name -> (texture, layout, manifest record), made on first use.
        self._images: dict[str, tuple] | None = None
        self.image_samplers: dict[str, object] = {}
        # Shader storage buffers (`bufferObject.<index>`): index -> buffer, made and zeroed once.
        self._buffers: dict[int, object] | None = None
        # Moved shared arrays: (program key, binding) -> buffer of the size of the last dispatch.
        self._shared: dict[tuple[str, int], object] = {}
        self._fullscreen_vbo = None
        self._frame = None

    # -- per frame ------------------------------------------------------------------------------

    def start_frame(self, frame) -> None:
        """Clear the images declared ``clear=true``, bind the storage buffers, update the lightmap."""
        self._frame = frame
        self.clear_images()
        self.bind_buffers()
        if "lightmap" in self._aux:
            self.update_lightmap(frame)

    # -- atlas and generated textures -----------------------------------------------------------

    def ensure_atlas(self, atlas: np.ndarray | None, programs: Iterable = (), force: bool = False) -> None:
        """Upload ``atlas``; without one, the default atlas once any of ``programs`` samples it (or ``force``)."""
        if self.atlas is not None and atlas is None:
            return
        if atlas is None:
            if not force and not any("gtexture" in cp.writer.samplers or "texture" in cp.writer.samplers
                                     or "tex" in cp.writer.samplers for cp in programs):
                return
            atlas = block_atlas()
        atlas = np.ascontiguousarray(atlas, dtype=np.uint8)
        if self.atlas is not None:
            # A custom texture bound to the atlas resource must not keep the released texture.
            self._custom = {k: v for k, v in self._custom.items() if v is None or v.texture is not self.atlas}
            self.atlas.release()
        h, w = atlas.shape[:2]
        # Row 0 of the atlas is uploaded first, so v = 0 is the atlas's top row, as in Minecraft.
        tex = self.ctx.texture((w, h), 4, atlas.tobytes())
        levels = TexLevels()
        if levels.available and not (w & (w - 1) or h & (h - 1)):
            # The levels glGenerateMipmap gives on llvmpipe, made on the CPU (no blit shader to compile).
            chain = mip_chain(atlas)
            levels.define(self.ctx, tex, [(w, h)] + [(c.shape[1], c.shape[0]) for c in chain], chain)
        else:
            tex.build_mipmaps()
        tex.filter = (moderngl.NEAREST_MIPMAP_LINEAR, moderngl.NEAREST)
        self.atlas = tex
        self.atlas_size = (w, h)

    def aux_texture(self, name: str):
        """Small generated textures: lightmap, flat normals/specular, and typed dummies."""
        tex = self._aux.get(name)
        if tex is not None:
            return tex
        ctx = self.ctx
        if name == "lightmap":
            tex = ctx.texture((16, 16), 4, lightmap_data(1.0).tobytes())
        elif name == "normals":
            tex = ctx.texture((1, 1), 4, bytes([128, 128, 255, 255]))
        elif name == "specular":
            tex = ctx.texture((1, 1), 4, bytes([0, 0, 0, 0]))
        elif name == "black":
            tex = ctx.texture((1, 1), 4, bytes([0, 0, 0, 255]))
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
            self.update_lightmap(self._frame)
        return tex

    def update_lightmap(self, frame) -> None:
        cel = celestial(frame.values["worldTime"])
        level = daylight(cel.sky_angle) * (1.0 - frame.values["rainStrength"] * 0.3125)
        self._aux["lightmap"].write(lightmap_data(level).tobytes())

    def fullscreen_buffer(self):
        """The vertex buffer of the fullscreen triangle (:func:`enigma_runtime.uploads.fullscreen_vertices`)."""
        if self._fullscreen_vbo is None:
            self._fullscreen_vbo = self.ctx.buffer(fullscreen_vertices().tobytes())
        return self._fullscreen_vbo

    # -- custom textures ----------------------------------------------------------------------

    def custom_texture(self, name: str, stage: str) -> CustomTexture | None:
        """The custom texture ``name`` for the program stage ``stage`` (``*`` entries apply to all)."""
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
        span = Span(**entry["span"]) if isinstance(entry.get("span"), dict) else None
        name = entry["name"]
        is_colortex = name.startswith("colortex") or name in BUFFER_ALIASES
        kind = entry.get("kind")
        if kind == "resource":
            if entry.get("resource_kind") == "lightmap":
                return CustomTexture(name, self.aux_texture("lightmap"), 2, is_colortex)
            if entry.get("resource_kind") == "atlas":
                if self.atlas is None:
                    self.ensure_atlas(None, force=True)
                return CustomTexture(name, self.atlas, 2, is_colortex)
            if entry.get("resource_kind") in ("atlas_normals", "atlas_specular"):
                # The PBR atlases of a resource pack: the flat maps a geometry pass gets without one.
                aux = "normals" if entry["resource_kind"] == "atlas_normals" else "specular"
                return CustomTexture(name, self.aux_texture(aux), 2, is_colortex)
            self._warn(("resource", entry.get("resource")), "EP436", span,
                       f"Resource texture `{entry.get('resource')}` is not available in the runtime; `{name}` reads black")
            return CustomTexture(name, self.aux_texture("black"), 2, is_colortex)
        path = self.root / str(entry.get("path", ""))
        try:
            data = path.read_bytes()
        except OSError as exc:
            self._warn(("texture", name, entry.get("stage")), "EP435", span,
                       f"Texture `{entry.get('source', path.name)}` for `{name}` cannot be read: {exc.strerror or exc}")
            return None
        try:
            if kind == "raw":
                tex, dims, integer = self._raw_texture(entry, data)
            else:
                tex, dims, integer = self._png_texture(data), 2, False
        except (ValueError, OSError) as exc:
            self._warn(("texture", name, entry.get("stage")), "EP435", span,
                       f"Texture `{entry.get('source', path.name)}` for `{name}` cannot be loaded: {exc}")
            return None
        # A linearly filtered integer texture is incomplete in GL (it samples zero); raw files are
        # filtered linearly by default, and NVIDIA's driver samples integer ones nearest.
        nearest = entry.get("filter") == "nearest" or integer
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
        try:
            with Image.open(io.BytesIO(data)) as img:
                w, h = img.size
                if w * h > limit("texture_pixels"):  # read from the header: nothing decoded yet
                    raise ValueError(f"{w}x{h} pixels, more than a texture may hold. {raise_hint('texture_pixels')}")
                img = img.convert("RGBA")
                w, h = img.size
                pixels = img.tobytes()
        except (UnidentifiedImageError, Image.DecompressionBombError) as exc:
            raise ValueError(f"not a readable image ({exc})") from None
        # Top row first, as Minecraft uploads images.
        return self.ctx.texture((w, h), 4, pixels)

    def _raw_texture(self, entry: dict, data: bytes):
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
        if pixel_type not in _RAW_TYPES or pixel_format not in _RAW_COMPONENTS:
            raise ValueError(f"pixel format `{pixel_format}` / type `{pixel_type}` is not supported")
        np_kind, nbytes = _RAW_TYPES[pixel_type]
        comps = _RAW_COMPONENTS[pixel_format]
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
        integer = info is not None and info.integer
        if target == "TEXTURE_3D" and len(dims) == 3:
            return self.ctx.texture3d(tuple(dims), comps, payload, alignment=1, dtype=dtype), 3, integer
        w = dims[0]
        h = dims[1] if len(dims) > 1 else 1
        return self.ctx.texture((w, h), comps, payload, alignment=1, dtype=dtype), 2, integer

    # -- custom images and storage buffers -------------------------------------------------------

    def custom_images(self) -> dict[str, tuple]:
        """The manifest's custom images as ``name -> (texture, layout, record)`` (created once; 2D or
        3D, sized in texels or relative to the frame). 1D images are reported and left out."""
        if self._images is not None:
            return self._images
        self._images = {}
        self.image_samplers = {}  # sampler name -> texture, looked up for every pass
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
                self._warn(("image", rec.get("name")), "EP435", span,
                           f"Custom image `{rec.get('name')}`: the runtime does not support {why}; it is not created")
                continue
            if len(dims) == 3:
                tex = self.ctx.texture3d(dims, layout.components, dtype=layout.dtype)
            else:
                tex = self.ctx.texture(dims, layout.components, dtype=layout.dtype, internal_format=layout.internal_format)
            # Integer textures must be sampled nearest (linear filtering leaves them incomplete).
            if layout.integer:
                tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._images[str(rec["name"])] = (tex, layout, rec)
            if rec.get("sampler"):
                self.image_samplers[str(rec["sampler"])] = tex
            self._zero_image(tex, layout, dims)
        return self._images

    def _zero_image(self, tex, layout, dims) -> None:
        count = layout.texel_bytes
        for d in dims:
            count *= d
        tex.write(bytes(count))

    def clear_images(self) -> None:
        """Iris clears the images declared with clear=true at the start of every frame."""
        for tex, layout, rec in self.custom_images().values():
            if rec.get("clear"):
                size = tuple(tex.size) if hasattr(tex, "size") else ()
                self._zero_image(tex, layout, size)

    def bind_buffers(self) -> None:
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
                    self._warn(("buffer", rec.get("index")), "EP435", span,
                               f"Storage buffer {rec.get('index')} would be {size} bytes at this size; it is not created")
                    continue
                buf = self.ctx.buffer(reserve=size)
                buf.clear()
                self._buffers[int(rec["index"])] = buf
        for index, buf in self._buffers.items():
            buf.bind_to_storage_buffer(binding=index)

    def bind_shared(self, key: str, spill: SharedSpill, groups: int) -> None:
        """Bind, for a dispatch of ``groups`` work groups of program ``key``, a zeroed buffer of
        ``groups`` slices at the binding of each of its moved ``shared`` arrays."""
        for array in spill.arrays:
            size = max(1, groups) * array.slice_bytes
            buf = self._shared.get((key, array.binding))
            if buf is None or buf.size != size:
                if buf is not None:
                    buf.release()
                buf = self.ctx.buffer(reserve=size)
                self._shared[(key, array.binding)] = buf
            buf.clear()
            buf.bind_to_storage_buffer(binding=array.binding)

    def restore_bindings(self, bindings: Iterable[int]) -> None:
        """Bind the manifest's storage buffers back at ``bindings`` (a moved shared array used them)."""
        for binding in bindings:
            buf = (self._buffers or {}).get(binding)
            if buf is not None:
                buf.bind_to_storage_buffer(binding=binding)

    # -- release --------------------------------------------------------------------------------

    def release(self) -> None:
        """Free every texture, image and buffer made so far."""
        for obj in list(self._aux.values()) + [self.atlas, self._fullscreen_vbo]:
            if obj is not None:
                obj.release()
        for tex, _layout, _record in (self._images or {}).values():
            tex.release()
        self._images = None
        self.image_samplers = {}
        for buf in (self._buffers or {}).values():
            buf.release()
        self._buffers = None
        for buf in self._shared.values():
            buf.release()
        self._shared.clear()
        shared = {id(t) for t in self._aux.values()} | {id(self.atlas)}
        for ct in self._custom.values():
            # The lightmap and atlas resources are the runtime's own textures, released with them.
            if ct is not None and id(ct.texture) not in shared:
                ct.texture.release()
        self._aux.clear()
        self._custom.clear()
        self.atlas = self._fullscreen_vbo = None
