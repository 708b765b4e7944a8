"""Turn level 0 of a render target into its whole mip chain with compute shaders (the seed's four filters).

One dispatch per level: an 8×8 work group per block of destination texels reads the four source
texels of level ``i`` with ``texelFetch`` and writes their filtered value to level ``i + 1`` with
``imageStore``; a texture-fetch barrier separates the levels. Level sizes follow GL (halve, round
down, never below 1); a source with an odd size loses its last row or column, and a source of size 1
reads its only texel twice (the reads are clamped to the last texel).

Filters (``mipmap.colortexN`` in ``shaders.properties``, ``mipmap_filter`` in the manifest):

* ``box``: the plain mean of the four texels;
* ``alpha``: colour weighted by alpha, ``rgb = Σ(rgb·a) / Σa``, ``a = mean(a)``; four fully
  transparent texels fall back to the plain mean, so their colour is not lost;
* ``srgb``: the mean in linear light (decode sRGB, average, encode); alpha stays linear;
* ``alpha_srgb``: both.

Formats an image cannot store (three-channel RGB formats, ``RGB5_A1``, the padded substitutes) and
depth formats keep the driver's ``glGenerateMipmap`` (a box filter); integer formats are not
filterable and get no mip chain, as in GL.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from .context import TexLevels
from .formats import layout_for

__all__ = ["FILTERS", "ImageFormat", "MipmapGenerator", "image_format", "mip_sizes", "mipmap_source"]

#: The filter names of the manifest's ``mipmap_filter``.
FILTERS = ("box", "alpha", "srgb", "alpha_srgb")

#: Work-group size of the generation shaders (x and y).
LOCAL_SIZE = 8

# GL_TEXTURE_FETCH_BARRIER_BIT: the next level reads this one through texelFetch.
_FETCH_BARRIER = 0x00000008


@dataclass(frozen=True, slots=True)
class ImageFormat:
    """How a texture is declared as a GLSL image.

    Attributes:
        qualifier: The layout format qualifier (``rgba16f``, ``r11f_g11f_b10f``, ``r32ui``).
        kind: ``float`` (float and normalized formats, ``image2D``), ``int`` (``iimage2D``) or
            ``uint`` (``uimage2D``).
    """

    qualifier: str
    kind: str

    @property
    def gl_enum(self) -> int:
        """The GL internal format to bind the image with.

        moderngl's ``bind_to_image`` otherwise derives it from the component count and dtype,
        which for a packed texture (``R11F_G11F_B10F``) names ``RGB16F``: an invalid image
        format, so every store is silently dropped.
        """
        return _GL_ENUMS[self.qualifier]

    @property
    def image_type(self) -> str:
        """``image2D``, ``iimage2D`` or ``uimage2D``."""
        return {"float": "image2D", "int": "iimage2D", "uint": "uimage2D"}[self.kind]


# (components, moderngl dtype) -> (qualifier suffix, kind); the prefix comes from the component count.
_IMAGE_SUFFIX = {
    "f1": ("8", "float"),
    "f2": ("16f", "float"),
    "f4": ("32f", "float"),
    "nu2": ("16", "float"),
    # The snorm formats are left out on purpose: llvmpipe (Mesa 22.3) stores half the value, and
    # garbage for negative values, through `rg8_snorm`/`rgba16_snorm` images, while its
    # framebuffer writes are right. They stay on the fragment path and glGenerateMipmap.
    "i1": ("8i", "int"),
    "i2": ("16i", "int"),
    "i4": ("32i", "int"),
    "u1": ("8ui", "uint"),
    "u2": ("16ui", "uint"),
    "u4": ("32ui", "uint"),
}
_PREFIX = {1: "r", 2: "rg", 4: "rgba"}
# The packed formats GLSL can name; GL enum -> qualifier.
_PACKED_IMAGE = {0x8059: "rgb10_a2", 0x8C3A: "r11f_g11f_b10f"}
_GL_ENUMS = {
    "rgba32f": 0x8814, "rgba16f": 0x881A, "rg32f": 0x8230, "rg16f": 0x822F, "r32f": 0x822E, "r16f": 0x822D,
    "r11f_g11f_b10f": 0x8C3A, "rgb10_a2": 0x8059,
    "rgba16": 0x805B, "rgba8": 0x8058, "rg16": 0x822C, "rg8": 0x822B, "r16": 0x822A, "r8": 0x8229,
    "rgba16_snorm": 0x8F9B, "rgba8_snorm": 0x8F97, "rg16_snorm": 0x8F99, "rg8_snorm": 0x8F95,
    "r16_snorm": 0x8F98, "r8_snorm": 0x8F94,
    "rgba32i": 0x8D82, "rgba16i": 0x8D88, "rgba8i": 0x8D8E, "rg32i": 0x823B, "rg16i": 0x8239, "rg8i": 0x8237,
    "r32i": 0x8235, "r16i": 0x8233, "r8i": 0x8231,
    "rgba32ui": 0x8D70, "rgba16ui": 0x8D76, "rgba8ui": 0x8D7C, "rg32ui": 0x823C, "rg16ui": 0x823A,
    "rg8ui": 0x8238, "r32ui": 0x8236, "r16ui": 0x8234, "r8ui": 0x8232,
}


def image_format(layout) -> ImageFormat | None:
    """The image declaration of a texture layout, or None when the runtime does not store it as an image.

    None for what GLSL images cannot hold (three-channel formats, ``RGB5_A1``, ``RGB9_E5``, depth)
    and for the snorm formats, whose image stores are wrong on llvmpipe.

    Args:
        layout: A :class:`enigma_runtime.formats.TextureLayout` (the texture as created), or a
            manifest format name (``"RGBA16F"``).

    Examples:
        >>> image_format("RGBA16F")
        ImageFormat(qualifier='rgba16f', kind='float')
        >>> image_format("R11F_G11F_B10F").qualifier, image_format("RG8_SNORM")
        ('r11f_g11f_b10f', None)
        >>> image_format("R32UI").image_type
        'uimage2D'
        >>> image_format("RGB8") is None, image_format("RGB16F") is None, image_format("RGB5_A1") is None
        (True, True, True)
    """
    if isinstance(layout, str):
        layout = layout_for(layout)
        if layout.padded:
            return None
    if layout is None or layout.depth:
        return None
    if layout.internal_format is not None:
        qualifier = _PACKED_IMAGE.get(layout.internal_format)
        return ImageFormat(qualifier, "float") if qualifier else None
    prefix = _PREFIX.get(layout.components)
    suffix = _IMAGE_SUFFIX.get(layout.dtype)
    if prefix is None or suffix is None:
        return None
    return ImageFormat(prefix + suffix[0], suffix[1])


def mip_sizes(size: tuple[int, int]) -> list[tuple[int, int]]:
    """Sizes of every level of a full GL mip chain, level 0 first.

    Examples:
        >>> mip_sizes((37, 20))
        [(37, 20), (18, 10), (9, 5), (4, 2), (2, 1), (1, 1)]
        >>> mip_sizes((1, 1))
        [(1, 1)]
    """
    w, h = max(1, int(size[0])), max(1, int(size[1]))
    out = [(w, h)]
    while w > 1 or h > 1:
        w, h = max(1, w // 2), max(1, h // 2)
        out.append((w, h))
    return out


_SRGB_FUNCTIONS = """
// The sRGB transfer functions, piecewise as IEC 61966-2-1 defines them. pow() only ever sees
// values inside its own branch, so negative or HDR inputs give no NaN.
vec3 enigmaMipDecode(vec3 c) {
    vec3 curve = pow((max(c, vec3(0.04045)) + 0.055) / 1.055, vec3(2.4));
    return mix(curve, c / 12.92, lessThanEqual(c, vec3(0.04045)));
}
vec3 enigmaMipEncode(vec3 c) {
    vec3 curve = 1.055 * pow(max(c, vec3(0.0031308)), vec3(1.0 / 2.4)) - 0.055;
    return mix(curve, c * 12.92, lessThanEqual(c, vec3(0.0031308)));
}
"""


def mipmap_source(filter: str, fmt: ImageFormat) -> str:
    """The compute shader that writes one level from the one above with ``filter``.

    Uniforms: ``enigma_mipSource`` (the texture, read at level ``enigma_mipLevel``),
    ``enigma_mipSourceMax`` (the last texel of that level) and the image ``enigma_mipTarget``.

    Raises:
        ValueError: ``filter`` is not one of :data:`FILTERS`, or ``fmt`` is not a float format.
    """
    if filter not in FILTERS:
        raise ValueError(f"unknown mipmap filter {filter!r}")
    if fmt.kind != "float":
        raise ValueError(f"image format {fmt.qualifier!r} cannot be filtered")
    srgb = filter in ("srgb", "alpha_srgb")
    alpha = filter in ("alpha", "alpha_srgb")
    lines = [
        "#version 430 core",
        f"layout(local_size_x = {LOCAL_SIZE}, local_size_y = {LOCAL_SIZE}) in;",
        "uniform sampler2D enigma_mipSource;",
        "uniform int enigma_mipLevel;",
        "uniform ivec2 enigma_mipSourceMax;",
        f"layout({fmt.qualifier}) uniform writeonly image2D enigma_mipTarget;",
        _SRGB_FUNCTIONS if srgb else "",
        "vec4 enigmaMipTexel(ivec2 p) {",
        "    vec4 t = texelFetch(enigma_mipSource, min(p, enigma_mipSourceMax), enigma_mipLevel);",
        "    return vec4(enigmaMipDecode(t.rgb), t.a);" if srgb else "    return t;",
        "}",
        "void main() {",
        "    ivec2 p = ivec2(gl_GlobalInvocationID.xy);",
        "    if (any(greaterThanEqual(p, imageSize(enigma_mipTarget)))) {",
        "        return;",
        "    }",
        "    ivec2 s = 2 * p;",
        "    vec4 t0 = enigmaMipTexel(s);",
        "    vec4 t1 = enigmaMipTexel(s + ivec2(1, 0));",
        "    vec4 t2 = enigmaMipTexel(s + ivec2(0, 1));",
        "    vec4 t3 = enigmaMipTexel(s + ivec2(1, 1));",
        # Quarter each term before adding: four HDR values near the RGBA16F maximum stay finite
        # even where a driver evaluates in half precision.
        "    vec4 mean = 0.25 * t0 + 0.25 * t1 + 0.25 * t2 + 0.25 * t3;",
    ]
    if alpha:
        lines += [
            "    float weight = t0.a + t1.a + t2.a + t3.a;",
            "    vec4 result = mean;",
            "    if (weight > 0.0) {",
            "        result.rgb = (t0.rgb * t0.a + t1.rgb * t1.a + t2.rgb * t2.a + t3.rgb * t3.a) / weight;",
            "    }",
        ]
    else:
        lines.append("    vec4 result = mean;")
    if srgb:
        lines.append("    result.rgb = enigmaMipEncode(result.rgb);")
    lines += ["    imageStore(enigma_mipTarget, p, result);", "}", ""]
    return "\n".join(lines)


class MipmapGenerator:
    """Compute-shader mip chains for one moderngl context; shader variants compile on first use.

    A texture's levels are allocated once (by one ``glGenerateMipmap``, which also defines them for
    the driver's completeness rules); every later generation is compute only. While generated,
    the texture samples with mipmapped minification, until :meth:`reset_filters`.

    Attributes:
        ctx: The moderngl context.
        fallbacks: ``(format name, filter)`` pairs that went through ``glGenerateMipmap`` instead
            (a box filter whatever the asked filter).
    """

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self.fallbacks: set[tuple[str, str]] = set()
        self._programs: dict[tuple[str, str], object] = {}
        # id(texture) -> (texture, size): textures whose levels exist. The texture rides along so
        # its id cannot be reused while cached.
        self._allocated: dict[int, tuple[object, tuple[int, int]]] = {}
        self._filtered: dict[int, tuple[object, bool]] = {}
        self._levels: TexLevels | None = None  # made on the first allocation

    def supports(self, layout) -> bool:
        """Whether ``layout`` (a TextureLayout or format name) is generated by compute."""
        fmt = image_format(layout)
        return fmt is not None and fmt.kind == "float"

    def generate(self, texture, layout, filter: str = "box", nearest: bool = False) -> bool:
        """Fill levels 1… of ``texture`` from level 0 and switch it to mipmapped sampling.

        Args:
            texture: A moderngl 2D texture.
            layout: Its :class:`enigma_runtime.formats.TextureLayout` (the texture as created).
            filter: One of :data:`FILTERS`; an unknown name generates with ``box``.
            nearest: The target samples with nearest filtering (``NEAREST_MIPMAP_NEAREST``).

        Returns:
            True when the compute path ran; False for the ``glGenerateMipmap`` fallback or an
            integer format (which gets no mip chain).
        """
        filter = filter if filter in FILTERS else "box"
        if getattr(layout, "integer", False):
            return False
        fmt = image_format(layout)
        if fmt is None or fmt.kind != "float":
            texture.build_mipmaps()
            self.fallbacks.add((getattr(layout, "name", str(layout)), filter))
            self._set_filter(texture, nearest)
            return False
        sizes = mip_sizes(texture.size)
        key = id(texture)
        if self._allocated.get(key) != (texture, texture.size):
            # The compute pass fills every level: define them without glGenerateMipmap, whose blit
            # shader llvmpipe compiles in every process (TexLevels).
            if self._levels is None:
                self._levels = TexLevels()
            if self._levels.available:
                self._levels.define(self.ctx, texture, sizes)
            else:
                texture.build_mipmaps()
            self._allocated[key] = (texture, texture.size)
        self._set_filter(texture, nearest)
        if len(sizes) == 1:
            return True
        program = self._program(filter, fmt)
        texture.use(location=0)
        program["enigma_mipSource"].value = 0
        program["enigma_mipTarget"].value = 0
        for level in range(len(sizes) - 1):
            (sw, sh), (dw, dh) = sizes[level], sizes[level + 1]
            texture.bind_to_image(0, read=False, write=True, level=level + 1, format=fmt.gl_enum)
            program["enigma_mipLevel"].value = level
            program["enigma_mipSourceMax"].value = (sw - 1, sh - 1)
            program.run(-(-dw // LOCAL_SIZE), -(-dh // LOCAL_SIZE), 1)
            last = level == len(sizes) - 2
            # The last level is read by whatever comes next (sampling, copies, read-backs).
            self.ctx.memory_barrier(moderngl.ALL_BARRIER_BITS if last else _FETCH_BARRIER)
        return True

    def _program(self, filter: str, fmt: ImageFormat):
        key = (filter, fmt.qualifier)
        program = self._programs.get(key)
        if program is None:
            program = self.ctx.compute_shader(mipmap_source(filter, fmt))
            self._programs[key] = program
        return program

    def _set_filter(self, texture, nearest: bool) -> None:
        if nearest:
            texture.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
        else:
            texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        self._filtered[id(texture)] = (texture, nearest)

    def reset_filters(self) -> None:
        """Plain (non-mipmapped) sampling again for every texture generated since the last reset."""
        for texture, nearest in self._filtered.values():
            f = moderngl.NEAREST if nearest else moderngl.LINEAR
            try:
                texture.filter = (f, f)
            except moderngl.Error:  # released with its pipeline's targets
                pass
        self._filtered.clear()

    def release(self) -> None:
        """Free the compiled shader variants (the textures belong to their owner)."""
        for program in self._programs.values():
            program.release()
        self._programs.clear()
        self._allocated.clear()
        self._filtered.clear()
