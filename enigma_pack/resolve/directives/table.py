"""The table of const-directive names: what each name (and alias) sets, and how its value reads.

Built once from Iris's directive list: per-target formats and clears, shadow
and pack-wide settings, and the per-program names (``colortexNMipmapEnabled``, ``workGroups``).
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from typing import Sequence

from ...core.vocabulary import LEGACY_COLOR_NAMES
from .text import MAX_COLOR_BUFFERS


@dataclass(frozen=True, slots=True)
class _Setting:
    canonical: str  # the directive's canonical name (aliases resolve to it), key of `spans`
    kind: str  # value kind: int float bool vec2 ivec3 vec4 format
    scope: str  # colortex depthtex shadowtex shadowcolor shadow pack program
    index: int | None  # target index for the per-target scopes
    field: str  # key in the target dict, the shadow/pack dict, or the program result


_TARGET_COUNTS = {"colortex": MAX_COLOR_BUFFERS, "depthtex": 3, "shadowtex": 2, "shadowcolor": 8}


def _build_settings() -> dict[str, _Setting]:
    table: dict[str, _Setting] = {}

    def add(names: Sequence[str], setting: _Setting) -> None:
        for name in names:
            table[name] = setting

    for n in range(MAX_COLOR_BUFFERS):
        prefixes = [f"colortex{n}"] + ([LEGACY_COLOR_NAMES[n]] if n < len(LEGACY_COLOR_NAMES) else [])
        for suffix, kind, scope, fld in (
            ("Format", "format", "colortex", "format"),
            ("Clear", "bool", "colortex", "clear"),
            ("ClearColor", "vec4", "colortex", "clear_color"),
            ("MipmapEnabled", "bool", "program", "mipmap"),
        ):
            add([p + suffix for p in prefixes], _Setting(f"colortex{n}{suffix}", kind, scope, n, fld))
    for n in range(3):
        add([f"depthtex{n}Format"], _Setting(f"depthtex{n}Format", "format", "depthtex", n, "format"))
    for n in range(2):
        add([f"shadowtex{n}Format"], _Setting(f"shadowtex{n}Format", "format", "shadowtex", n, "format"))
    for n in range(8):
        for suffix, kind, fld in (
            ("Format", "format", "format"),
            ("Clear", "bool", "clear"),
            ("ClearColor", "vec4", "clear_color"),
        ):
            add([f"shadowcolor{n}{suffix}"], _Setting(f"shadowcolor{n}{suffix}", kind, "shadowcolor", n, fld))
        # Iris registers these per-index names in a loop over a map that is still empty at that point,
        # so in practice it never reads them. OptiFine documents them and the
        # meaning is plain, so enigma-pack implements them.
        add(
            [f"shadowcolor{n}Mipmap", f"shadowColor{n}Mipmap"],
            _Setting(f"shadowcolor{n}Mipmap", "bool", "shadow", None, f"shadowcolor{n}Mipmap"),
        )
        add(
            [f"shadowcolor{n}Nearest", f"shadowColor{n}Nearest", f"shadowColor{n}MinMagNearest"],
            _Setting(f"shadowcolor{n}Nearest", "bool", "shadow", None, f"shadowcolor{n}Nearest"),
        )

    def scalar(scope: str, kind: str, *names: str) -> None:
        canonical = names[0]
        add(names, _Setting(canonical, kind, scope, None, canonical))

    scalar("shadow", "int", "shadowMapResolution")
    for name in (
        "shadowMapFov",
        "shadowDistance",
        "shadowNearPlane",
        "shadowFarPlane",
        "voxelDistance",
        "entityShadowDistanceMul",
        "shadowDistanceRenderMul",
        "shadowIntervalSize",
    ):
        scalar("shadow", "float", name)
    for name in (
        "shadowHardwareFiltering",
        "shadowHardwareFiltering0",
        "shadowHardwareFiltering1",
        "generateShadowMipmap",
        "generateShadowColorMipmap",
        "shadowtex1Mipmap",
    ):
        scalar("shadow", "bool", name)
    scalar("shadow", "bool", "shadowtex0Mipmap", "shadowtexMipmap")
    scalar("shadow", "bool", "shadowtex0Nearest", "shadowtexNearest", "shadow0MinMagNearest")
    scalar("shadow", "bool", "shadowtex1Nearest", "shadow1MinMagNearest")

    scalar("pack", "int", "noiseTextureResolution")
    for name in (
        "sunPathRotation",
        "ambientOcclusionLevel",
        "wetnessHalflife",
        # Iris's handler for drynessHalflife stores the value into the *wetness* half-life (a
        # copy-paste slip), so in Iris this directive overwrites
        # wetnessHalflife and the dryness half-life stays 200. We implement the evident intent: the
        # value is the dryness half-life.
        "drynessHalflife",
        "eyeBrightnessHalflife",
        "centerDepthHalflife",
    ):
        scalar("pack", "float", name)

    add(["workGroups"], _Setting("workGroups", "ivec3", "program", None, "work_groups"))
    add(["workGroupsRender"], _Setting("workGroupsRender", "vec2", "program", None, "work_groups_render"))
    return table


_SETTINGS: dict[str, _Setting] = _build_settings()
_SETTINGS_BY_LOWER: dict[str, str] = {name.lower(): name for name in _SETTINGS}
_TARGET_NAME_RE = re.compile(
    r"(colortex|depthtex|shadowtex|shadowcolor|shadowColor)([0-9]+)"
    r"(Format|Clear|ClearColor|MipmapEnabled|Mipmap|Nearest|MinMagNearest)"
)
_POSITIVE = frozenset({"shadowMapResolution", "noiseTextureResolution"})

_KIND_WORDS = {
    "int": "an integer",
    "float": "a number",
    "bool": "`true` or `false`",
    "vec2": "a `vec2(x, y)`",
    "ivec3": "an `ivec3(x, y, z)` of integers",
    "vec4": "a `vec4(r, g, b, a)`",
    "format": "a format name",
}
_KIND_EXAMPLES = {
    "int": "2048",
    "float": "128.0",
    "bool": "true",
    "vec2": "vec2(0.5, 0.5)",
    "ivec3": "ivec3(16, 16, 1)",
    "vec4": "vec4(0.0, 0.0, 0.0, 1.0)",
    "format": "RGBA16F",
}
_VECTOR_SIZES = {"vec2": 2, "ivec3": 3, "vec4": 4}


@functools.lru_cache(maxsize=1)
def _settings_by_length() -> dict[int, tuple[str, ...]]:
    out: dict[int, list[str]] = {}
    for n in _SETTINGS:
        out.setdefault(len(n), []).append(n)
    return {k: tuple(v) for k, v in out.items()}
