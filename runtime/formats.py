"""Turn manifest render-target format names into moderngl texture layouts (components, dtype).

The manifest spells formats with Iris's internal-format names (``RGBA16F``, ``R11F_G11F_B10F``,
``DEPTH_COMPONENT24``); :data:`enigma_pack.core.formats.FORMATS` says how each texel is stored.
This module maps that onto what moderngl can create: a component count, a moderngl dtype string and,
for packed formats, an explicit GL internal format. Formats a driver cannot render to are padded to a
renderable one once per context (see :func:`renderable_layout`), and the substitution is reported.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import moderngl

from enigma_pack.core.formats import FORMATS, canonical_format

__all__ = ["TextureLayout", "layout_for", "renderable_layout", "GL_INTERNAL"]

# moderngl dtype per channel storage of `FormatInfo.dtype`. The normalized kinds need moderngl's
# `nu`/`ni` spellings: plain `u2` would be an integer texture, which samples only through usampler.
_DTYPE = {
    "u8": "f1",
    "s8": "ni1",
    "u16": "nu2",
    "s16": "ni2",
    "f16": "f2",
    "f32": "f4",
    "i8": "i1",
    "ui8": "u1",
    "i16": "i2",
    "ui16": "u2",
    "i32": "i4",
    "ui32": "u4",
}

#: GL enums of the packed formats, which moderngl only creates through ``internal_format``.
GL_INTERNAL = {
    "RGB5_A1": 0x8057,
    "RGB10_A2": 0x8059,
    "R11F_G11F_B10F": 0x8C3A,
}

# (components, dtype, internal format) of each packed format. The upload type only has to be legal
# for the internal format; the targets are never uploaded from the CPU except when cleared.
_PACKED = {
    "RGB5_A1": (4, "f1", GL_INTERNAL["RGB5_A1"]),
    "RGB10_A2": (4, "f1", GL_INTERNAL["RGB10_A2"]),
    "R11F_G11F_B10F": (3, "f2", GL_INTERNAL["R11F_G11F_B10F"]),
    # R3_G3_B2 and RGB9_E5 are not colour-renderable in core GL: store them in the nearest
    # renderable format with at least their precision, and say so (`padded`).
    "R3_G3_B2": (4, "f1", None),
    "RGB9_E5": (4, "f2", None),
}


@dataclass(frozen=True, slots=True)
class TextureLayout:
    """How the runtime creates the texture of one render-target format.

    Attributes:
        name: The manifest's canonical format name.
        components: Channels of the moderngl texture (1-4).
        dtype: moderngl dtype string (``f1``, ``f2``, ``nu2``, ``i4``, ...).
        internal_format: Explicit GL internal format (packed formats), else None.
        depth: A depth format: created with ``ctx.depth_texture`` (always 24-bit depth).
        integer: Read through ``isampler``/``usampler``; filtering must be nearest.
        padded: The texture stores more than the format asks for (an RGB format kept as RGBA, a
            non-renderable packed format replaced), so reads of the extra channel differ from Iris.
        requested: The format the manifest asked for (differs from ``name`` only for unknown names).
    """

    name: str
    components: int
    dtype: str
    internal_format: int | None = None
    depth: bool = False
    integer: bool = False
    padded: bool = False
    requested: str = ""

    @property
    def texel_bytes(self) -> int:
        """Bytes per texel as stored (depth: 4; ``f2``/``nu2``/``i2``… count their digits)."""
        if self.depth:
            return 4
        digits = "".join(c for c in self.dtype if c.isdigit())
        return self.components * (int(digits) if digits else 4)


def layout_for(name: str) -> TextureLayout:
    """Return the texture layout of a manifest format name, before any renderability check.

    Unknown names (a newer compiler, a hand-edited manifest) fall back to RGBA8 with
    ``padded=True``, so a caller can report the substitution.

    Examples:
        >>> layout_for("RGBA16F").dtype, layout_for("RGBA16F").components
        ('f2', 4)
        >>> layout_for("rgba16").dtype
        'nu2'
        >>> layout_for("DEPTH_COMPONENT32F").depth
        True
        >>> layout_for("RGB9_E5").padded
        True
    """
    canon = canonical_format(name) or ""
    info = FORMATS.get(canon)
    if info is None:
        return TextureLayout("RGBA8", 4, "f1", padded=True, requested=name)
    if info.depth:
        return TextureLayout(canon, 1, "f4", depth=True, requested=name)
    if info.dtype == "packed":
        components, dtype, internal = _PACKED[canon]
        return TextureLayout(canon, components, dtype, internal, padded=internal is None, requested=name)
    return TextureLayout(canon, info.components, _DTYPE[info.dtype], integer=info.integer, requested=name)


def _pad(layout: TextureLayout) -> TextureLayout:
    if layout.internal_format is not None:
        # The packed float format is the only one that lands here: RGBA16F holds everything it can.
        return replace(layout, components=4, dtype="f2", internal_format=None, padded=True)
    return replace(layout, components=4, padded=True)


_PROBED: dict[tuple[int, str], TextureLayout] = {}


def renderable_layout(ctx, name: str) -> TextureLayout:
    """Return a layout for ``name`` that ``ctx`` can attach to a framebuffer.

    Three-channel formats are not required to be colour-renderable in GL 4.x (Mesa renders to
    RGB8 but not to every RGB float format, NVIDIA to neither on some versions), so each colour
    format is probed once per context with a 1x1 framebuffer; one that is refused is padded to
    four channels of the same type.
    """
    layout = layout_for(name)
    if layout.depth:
        return layout
    key = (id(ctx), layout.name + ("?" if layout.requested != layout.name else ""))
    cached = _PROBED.get(key)
    if cached is not None:
        return replace(cached, requested=name)
    result = layout
    if not _can_render(ctx, layout):
        padded = _pad(layout)
        result = padded if _can_render(ctx, padded) else replace(layout_for("RGBA16F"), padded=True)
    _PROBED[key] = result
    return replace(result, requested=name)


def _can_render(ctx, layout: TextureLayout) -> bool:
    tex = fbo = None
    try:
        tex = ctx.texture((1, 1), layout.components, dtype=layout.dtype, internal_format=layout.internal_format)
        fbo = ctx.framebuffer(color_attachments=[tex])
        return True
    except (moderngl.Error, ValueError, KeyError):
        return False
    finally:
        if fbo is not None:
            fbo.release()
        if tex is not None:
            tex.release()
