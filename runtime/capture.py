"""Turn GPU textures into numpy arrays (top row first) and numpy images into PNG files.

OpenGL stores row 0 at the bottom of the image, PNG at the top, so every read flips rows once here
and nowhere else.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from enigma_pack.core.atomic import write_atomic

__all__ = ["read_rgba8", "read_texture", "write_atomic", "write_png"]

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
