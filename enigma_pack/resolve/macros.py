"""Environment macros the compiler defines for every program (Iris's standard macros).

The build is driver-independent, so vendor/renderer macros (``MC_GL_VENDOR_*``) are not defined; a
flattened program only receives the macros it mentions.
"""

from __future__ import annotations

from ..core.vocabulary import RENDER_STAGES

STAGE_MACROS = {
    "vertex": "ENIGMA_STAGE_VERTEX",
    "geometry": "ENIGMA_STAGE_GEOMETRY",
    "fragment": "ENIGMA_STAGE_FRAGMENT",
    "compute": "ENIGMA_STAGE_COMPUTE",
    "tess_control": "ENIGMA_STAGE_TESS_CONTROL",
    "tess_eval": "ENIGMA_STAGE_TESS_EVAL",
}


#: Biome categories (``biome_category`` uniform values), exposed as ``CAT_<NAME>``.
BIOME_CATEGORIES = (
    "NONE TAIGA EXTREME_HILLS JUNGLE MESA PLAINS SAVANNA ICY THE_END BEACH FOREST OCEAN DESERT RIVER "
    "SWAMP MUSHROOM NETHER MOUNTAIN UNDERGROUND"
).split()

#: Vanilla biomes (``biome`` uniform values), exposed as ``BIOME_<NAME>``. The numbering is enigma-pack's
#: own (the game numbers biomes by registry order, which data packs change); the runtime uses the same.
BIOMES = (
    "THE_VOID PLAINS SUNFLOWER_PLAINS SNOWY_PLAINS ICE_SPIKES DESERT SWAMP MANGROVE_SWAMP FOREST "
    "FLOWER_FOREST BIRCH_FOREST DARK_FOREST OLD_GROWTH_BIRCH_FOREST OLD_GROWTH_PINE_TAIGA "
    "OLD_GROWTH_SPRUCE_TAIGA TAIGA SNOWY_TAIGA SAVANNA SAVANNA_PLATEAU WINDSWEPT_HILLS "
    "WINDSWEPT_GRAVELLY_HILLS WINDSWEPT_FOREST WINDSWEPT_SAVANNA JUNGLE SPARSE_JUNGLE BAMBOO_JUNGLE "
    "BADLANDS ERODED_BADLANDS WOODED_BADLANDS MEADOW CHERRY_GROVE GROVE SNOWY_SLOPES FROZEN_PEAKS "
    "JAGGED_PEAKS STONY_PEAKS RIVER FROZEN_RIVER BEACH SNOWY_BEACH STONY_SHORE WARM_OCEAN LUKEWARM_OCEAN "
    "DEEP_LUKEWARM_OCEAN OCEAN DEEP_OCEAN COLD_OCEAN DEEP_COLD_OCEAN FROZEN_OCEAN DEEP_FROZEN_OCEAN "
    "MUSHROOM_FIELDS DRIPSTONE_CAVES LUSH_CAVES DEEP_DARK NETHER_WASTES WARPED_FOREST CRIMSON_FOREST "
    "SOUL_SAND_VALLEY BASALT_DELTAS THE_END END_HIGHLANDS END_MIDLANDS SMALL_END_ISLANDS END_BARRENS "
    "PALE_GARDEN"
).split()


def standard_macros() -> dict[str, str]:
    m = {
        "ENIGMA": "1",
        "MC_VERSION": "12001",
        "MC_GL_VERSION": "450",
        "MC_GLSL_VERSION": "450",
        "MC_OS_LINUX": "",
        "IS_IRIS": "",
        "IRIS_VERSION": "10800",
        "IRIS_TAG_SUPPORT": "2",
        "MC_RENDER_QUALITY": "1.0",
        "MC_SHADOW_QUALITY": "1.0",
        "MC_HAND_DEPTH": "0.125",
        # Iris always binds the atlas's normal and specular maps (defaults where the resource pack
        # has none) and says so to every program; packs declare their PBR varyings under these.
        "MC_NORMAL_MAP": "",
        "MC_SPECULAR_MAP": "",
        "PPT_NONE": "0",
        "PPT_RAIN": "1",
        "PPT_SNOW": "2",
    }
    for i, name in enumerate(RENDER_STAGES):
        m[f"MC_RENDER_STAGE_{name}"] = str(i)
    for i, name in enumerate(BIOME_CATEGORIES):
        m[f"CAT_{name}"] = str(i)
    for i, name in enumerate(BIOMES):
        m[f"BIOME_{name}"] = str(i)
    return m


def stage_macros(stage: str) -> dict[str, str]:
    return {STAGE_MACROS[stage]: "1"}
