"""Turn GPU textures into numpy arrays (top row first) and numpy images into PNG files.

OpenGL stores row 0 at the bottom of the image, PNG at the top, so every read flips rows once here
and nowhere else.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

import numpy as np

from enigma_pack.core.atomic import write_atomic

from .context import proc_address_loader

__all__ = ["read_level", "read_rgba8", "read_texture", "write_atomic", "write_png"]

_DTYPES = {
    "f1": np.uint8, "f2": np.float16, "f4": np.float32, "u1": np.uint8, "u2": np.uint16, "u4": np.uint32,
    "i1": np.int8, "i2": np.int16, "i4": np.int32, "nu1": np.uint8, "nu2": np.uint16, "nu4": np.uint32,
    "ni1": np.int8, "ni2": np.int16, "ni4": np.int32,
}


def read_rgba8(texture) -> np.ndarray:
    """Read an RGBA8 texture as an ``(H, W, 4)`` uint8 array, top row first."""
    w, h = texture.size
    data = np.frombuffer(texture.read(alignment=1), dtype=np.uint8)
    return data.reshape(h, w, 4)[::-1].copy()


_GL_FORMATS = {1: 0x1903, 2: 0x8227, 3: 0x1907, 4: 0x1908}  # RED, RG, RGB, RGBA
_GL_TYPES = {"f1": 0x1401, "f2": 0x140B, "f4": 0x1406}  # UNSIGNED_BYTE, HALF_FLOAT, FLOAT


def read_level(ctx, texture, level: int) -> bytes:
    """The bytes of mip level ``level`` of a 2D colour texture of dtype ``f1``/``f2``/``f4``, bottom row
    first, as ``Texture.read(level=…)`` returns them; through ``glGetTexImage``, so it reads levels
    the runtime defined itself (:class:`enigma_runtime.context.TexLevels`), which moderngl refuses.

    Raises:
        ValueError: Another dtype, or no GL entry point.
    """
    if texture.dtype not in _GL_TYPES or texture.components not in _GL_FORMATS:
        raise ValueError(f"read_level reads f1/f2/f4 colour textures, not {texture.dtype}")
    loader = proc_address_loader()
    get = loader("glGetTexImage") if loader is not None else None
    store = loader("glPixelStorei") if loader is not None else None
    if not get or not store:
        raise ValueError("no glGetTexImage entry point")
    w, h = max(1, texture.size[0] >> level), max(1, texture.size[1] >> level)
    size = w * h * texture.components * np.dtype(_DTYPES[texture.dtype]).itemsize
    out = ctypes.create_string_buffer(size)
    texture.use(location=ctx.default_texture_unit)
    ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_int)(store)(0x0D05, 1)  # PACK_ALIGNMENT
    ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_int, ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p)(get)(
        0x0DE1, level, _GL_FORMATS[texture.components], _GL_TYPES[texture.dtype], out)
    return out.raw


def read_texture(texture) -> np.ndarray:
    """Read any 2D texture (colour or depth) as ``(H, W, C)`` float32, top row first.

    Normalized formats come back in 0..1 (-1..1 for signed), float formats as stored, integer formats
    as their integer values; depth textures as one channel of depth in 0..1.
    """
    w, h = texture.size
    if getattr(texture, "depth", False):
        data = np.frombuffer(texture.read(alignment=1), dtype=np.float32).reshape(h, w, 1)
        return data[::-1].copy()
    dtype = texture.dtype
    np_type = _DTYPES.get(dtype, np.uint8)
    comps = texture.components
    data = np.frombuffer(texture.read(alignment=1), dtype=np_type).reshape(h, w, comps)
    out = data.astype(np.float32)
    if dtype in ("f1", "nu1", "nu2", "nu4"):
        out /= float(np.iinfo(np_type).max)
    elif dtype in ("ni1", "ni2", "ni4"):
        out = np.maximum(out / float(np.iinfo(np_type).max), -1.0)
    return out[::-1].copy()


def write_png(image: np.ndarray, path: str | os.PathLike) -> Path:
    """Write an ``(H, W, 3|4)`` uint8 array to ``path`` atomically (a temp file, then a rename)."""
    from PIL import Image

    return write_atomic(path, lambda tmp: Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8)).save(tmp, format="PNG"))
