"""Iris's vocabulary that both the compiler and the runtime speak: buffer aliases and render stages.

One table per fact; the resolver, the GLSL scanner and the runtime's sampler binding all read these.
"""

from __future__ import annotations

#: Legacy names of the first eight colour buffers (OptiFine's ``gcolor`` … ``gaux4``) → colortex index.
BUFFER_ALIASES: dict[str, int] = {
    "gcolor": 0, "gdepth": 1, "gnormal": 2, "composite": 3,
    "gaux1": 4, "gaux2": 5, "gaux3": 6, "gaux4": 7,
}

#: The legacy colour-buffer names, in colortex order.
LEGACY_COLOR_NAMES: tuple[str, ...] = tuple(BUFFER_ALIASES)

#: Sampler names that read a target under another name → the canonical target.
SAMPLER_ALIASES: dict[str, str] = {
    **{name: f"colortex{index}" for name, index in BUFFER_ALIASES.items()},
    "gdepthtex": "depthtex0", "shadowcolor": "shadowcolor0", "shadowtex0HW": "shadowtex0",
    "shadowtex1HW": "shadowtex1",
}

#: Iris ``WorldRenderingPhase`` order: the ``MC_RENDER_STAGE_<NAME>`` macros and the ``renderStage``
#: uniform are the ordinals of this list.
RENDER_STAGES: tuple[str, ...] = tuple(
    "NONE SKY SUNSET CUSTOM_SKY SUN MOON STARS VOID TERRAIN_SOLID TERRAIN_CUTOUT_MIPPED TERRAIN_CUTOUT "
    "ENTITIES BLOCK_ENTITIES DESTROY OUTLINE DEBUG HAND_SOLID TERRAIN_TRANSLUCENT TRIPWIRE PARTICLES "
    "CLOUDS RAIN_SNOW WORLD_BORDER HAND_TRANSLUCENT".split()
)


def image_target(name: str) -> str | None:
    """The render target an image uniform binds, by Iris's exact names: ``colorimg3`` →
    ``colortex3`` (0–15), ``shadowcolorimg1`` → ``shadowcolor1`` (0–7); None for any other name.

    Examples:
        >>> image_target("colorimg9"), image_target("shadowcolorimg6"), image_target("colorimg16")
        ('colortex9', 'shadowcolor6', None)
    """
    for prefix, base, count in (("colorimg", "colortex", 16), ("shadowcolorimg", "shadowcolor", 8)):
        digits = name[len(prefix):]
        if name.startswith(prefix) and digits.isdigit() and int(digits) < count and digits == str(int(digits)):
            return f"{base}{digits}"
    return None
