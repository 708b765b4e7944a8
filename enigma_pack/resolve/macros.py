"""Environment macros the compiler defines for every program (the standard macros of IRIS-FORMAT §9.9).

The build is driver-independent, so vendor/renderer macros (``MC_GL_VENDOR_*``) are not defined; a
flattened program only receives the macros it mentions.
"""

from __future__ import annotations

#: Iris ``WorldRenderingPhase`` order, exposed as ``MC_RENDER_STAGE_<NAME>`` and the `renderStage` uniform.
RENDER_STAGES = (
    "NONE SKY SUNSET CUSTOM_SKY SUN MOON STARS VOID TERRAIN_SOLID TERRAIN_CUTOUT_MIPPED TERRAIN_CUTOUT "
    "ENTITIES BLOCK_ENTITIES DESTROY OUTLINE DEBUG HAND_SOLID TERRAIN_TRANSLUCENT TRIPWIRE PARTICLES "
    "CLOUDS RAIN_SNOW WORLD_BORDER HAND_TRANSLUCENT"
).split()

STAGE_MACROS = {
    "vertex": "ENIGMA_STAGE_VERTEX",
    "geometry": "ENIGMA_STAGE_GEOMETRY",
    "fragment": "ENIGMA_STAGE_FRAGMENT",
    "compute": "ENIGMA_STAGE_COMPUTE",
    "tess_control": "ENIGMA_STAGE_TESS_CONTROL",
    "tess_eval": "ENIGMA_STAGE_TESS_EVAL",
}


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
        "PPT_NONE": "0",
        "PPT_RAIN": "1",
        "PPT_SNOW": "2",
    }
    for i, name in enumerate(RENDER_STAGES):
        m[f"MC_RENDER_STAGE_{name}"] = str(i)
    return m


def stage_macros(stage: str) -> dict[str, str]:
    return {STAGE_MACROS[stage]: "1"}
