"""Render-target format names (Iris, GL and DXGI spellings) turned into one table of texel layouts.

Plain data only: the runtime imports this module, so it must never import lark, networkx or the
compiler stages. The keys of :data:`FORMATS` are the canonical names written into the manifest; they
are Iris's internal-format names (``InternalTextureFormat``) plus the sized GL depth formats.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class FormatInfo:
    """How one texel of a render-target format is stored.

    Attributes:
        name: Canonical name, the key in :data:`FORMATS` (``"RGBA16F"``).
        components: Channels the shader sees; 2 for depth-stencil formats (depth and stencil).
        dtype: Storage of one channel: ``u8 s8 u16 s16`` (normalized), ``f16 f32`` (float),
            ``i8 ui8 i16 ui16 i32 ui32`` (integer), or ``packed`` when channels share a word.
        normalized: Channels are fixed-point values read as floats in ``[0, 1]`` (or ``[-1, 1]``).
        integer: Channels are read as integers (``isampler``/``usampler``); sampling must be nearest.
        depth: A depth (or depth-stencil) format, usable only for depth attachments.
        gl_internal: The OpenGL sized internal format enum name.
        bits: Bits per texel, including padding the GL specification requires.
    """

    name: str
    components: int
    dtype: str
    normalized: bool
    integer: bool
    depth: bool
    gl_internal: str
    bits: int


_CHANNELS = ("R", "RG", "RGB", "RGBA")

# (suffix in the Iris name, dtype, bits per channel, normalized, integer)
_FAMILIES = (
    ("8", "u8", 8, True, False),
    ("8_SNORM", "s8", 8, True, False),
    ("16", "u16", 16, True, False),
    ("16_SNORM", "s16", 16, True, False),
    ("16F", "f16", 16, False, False),
    ("32F", "f32", 32, False, False),
    ("8I", "i8", 8, False, True),
    ("8UI", "ui8", 8, False, True),
    ("16I", "i16", 16, False, True),
    ("16UI", "ui16", 16, False, True),
    ("32I", "i32", 32, False, True),
    ("32UI", "ui32", 32, False, True),
)


def _build() -> dict[str, FormatInfo]:
    table: dict[str, FormatInfo] = {}
    # The RGB (three-channel) formats are kept as RGB although several drivers refuse to render to
    # them (RGB16F/RGB32F are not required colour-renderable formats in GL 4.x). The manifest records
    # what the pack asked for; the runtime may pad to RGBA when a framebuffer rejects the format.
    for channels in _CHANNELS:
        for suffix, dtype, channel_bits, normalized, integer in _FAMILIES:
            name = channels + suffix
            table[name] = FormatInfo(
                name=name,
                components=len(channels),
                dtype=dtype,
                normalized=normalized,
                integer=integer,
                depth=False,
                gl_internal="GL_" + name,
                bits=channel_bits * len(channels),
            )
    packed = (
        # name, components, normalized, bits
        ("R3_G3_B2", 3, True, 8),
        ("RGB5_A1", 4, True, 16),
        ("RGB10_A2", 4, True, 32),
        # The two shared-word float formats: no sign bit, so negative values written to them clamp
        # to zero. They are floats, hence not normalized.
        ("R11F_G11F_B10F", 3, False, 32),
        ("RGB9_E5", 3, False, 32),
    )
    for name, components, normalized, bits in packed:
        table[name] = FormatInfo(name, components, "packed", normalized, False, False, "GL_" + name, bits)
    depth = (
        ("DEPTH_COMPONENT16", 1, "u16", True, 16),
        # 24-bit depth has no channel type of its own; GL stores it in a 32-bit word.
        ("DEPTH_COMPONENT24", 1, "packed", True, 32),
        ("DEPTH_COMPONENT32F", 1, "f32", False, 32),
        ("DEPTH24_STENCIL8", 2, "packed", True, 32),
        # 32-bit float depth plus 8 stencil bits is laid out as 64 bits (24 unused) by GL.
        ("DEPTH32F_STENCIL8", 2, "packed", False, 64),
    )
    for name, components, dtype, normalized, bits in depth:
        table[name] = FormatInfo(name, components, dtype, normalized, False, True, "GL_" + name, bits)
    return table


FORMATS: dict[str, FormatInfo] = _build()
"""Every render-target format enigma-pack knows, keyed by canonical name."""


def _dxgi_aliases() -> dict[str, str]:
    out: dict[str, str] = {}
    # DXGI spells channels per component (R16G16B16A16) and the kind as a suffix; Iris/GL spell the
    # channel set once and the kind as a suffix of the size.
    per_channel = {1: "R{b}", 2: "R{b}G{b}", 3: "R{b}G{b}B{b}", 4: "R{b}G{b}B{b}A{b}"}
    kinds = {
        # (bits, DXGI kind) -> Iris suffix
        (8, "UNORM"): "8",
        (8, "SNORM"): "8_SNORM",
        (8, "UINT"): "8UI",
        (8, "SINT"): "8I",
        (16, "UNORM"): "16",
        (16, "SNORM"): "16_SNORM",
        (16, "FLOAT"): "16F",
        (16, "UINT"): "16UI",
        (16, "SINT"): "16I",
        (32, "FLOAT"): "32F",
        (32, "UINT"): "32UI",
        (32, "SINT"): "32I",
    }
    for count, pattern in per_channel.items():
        for (bits, kind), suffix in kinds.items():
            dxgi = pattern.format(b=bits) + "_" + kind
            iris = _CHANNELS[count - 1] + suffix
            out[dxgi] = iris
    # DXGI has no three-channel 8/16-bit formats; the generated names above do not exist in DXGI but
    # are unambiguous, so they are kept rather than filtered out.
    out.update(
        {
            "R11G11B10_FLOAT": "R11F_G11F_B10F",
            "R10G10B10A2_UNORM": "RGB10_A2",
            "R9G9B9E5_SHAREDEXP": "RGB9_E5",
            # DXGI's 5-5-5-1 format stores blue in the low bits; the channels a shader reads are the
            # same, and memory order is the driver's business, so it maps onto GL's RGB5_A1.
            "B5G5R5A1_UNORM": "RGB5_A1",
            "D16_UNORM": "DEPTH_COMPONENT16",
            # DXGI has no 24-bit depth without stencil; D24_UNORM_S8_UINT is what engines use for it.
            "D24_UNORM_S8_UINT": "DEPTH24_STENCIL8",
            "D32_FLOAT": "DEPTH_COMPONENT32F",
            "D32_FLOAT_S8X24_UINT": "DEPTH32F_STENCIL8",
        }
    )
    return out


ALIASES: dict[str, str] = {
    **_dxgi_aliases(),
    # Iris's default `RGBA` is GL's unsized internal format: the driver picks the storage, and every
    # desktop driver picks 8 bits per channel, unsigned normalized. Recording it as RGBA8 makes the
    # manifest say what the pack actually gets.
    "RGBA": "RGBA8",
}
"""Other spellings (DXGI names of the seed's ShaderBundles, unsized ``RGBA``) -> canonical name."""

_DXGI_PREFIX = "DXGI_FORMAT_"

# Case-insensitive lookup: Iris compares format names ignoring case, so `rgba16f` is RGBA16F.
_LOOKUP: dict[str, str] = {
    **{alias.upper(): target for alias, target in ALIASES.items()},
    **{name.upper(): name for name in FORMATS},
}


def canonical_format(name: str) -> str | None:
    """Return the canonical format name for any accepted spelling, or None if unknown.

    Comparison ignores case and surrounding whitespace; the DXGI enum prefix ``DXGI_FORMAT_`` is
    accepted and dropped, since C++ code written for the seed's engine uses the full enum name.

    Examples:
        >>> canonical_format("rgba16f")
        'RGBA16F'
        >>> canonical_format("R16G16B16A16_FLOAT")
        'RGBA16F'
        >>> canonical_format("RGBA")
        'RGBA8'
        >>> canonical_format("RGBA17F") is None
        True
    """
    key = name.strip().upper()
    if key.startswith(_DXGI_PREFIX):
        key = key[len(_DXGI_PREFIX) :]
    return _LOOKUP.get(key)


def format_names() -> list[str]:
    """Every accepted spelling (canonical names and aliases), for did-you-mean suggestions."""
    return sorted(set(FORMATS) | set(ALIASES))


__all__ = ["FormatInfo", "FORMATS", "ALIASES", "canonical_format", "format_names"]
