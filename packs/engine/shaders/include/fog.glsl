// fog.glsl: vanilla-style distance fog, turning a view position into a fogged colour.
//
// Follows `fogMode` (linear, exp, exp2), `fogShape` (sphere or cylinder) and `fogStart`/`fogEnd`/
// `fogDensity`. Linear fog with `fogEnd <= fogStart` means no fog.

#ifndef ENIGMA_FOG_GLSL
#define ENIGMA_FOG_GLSL

#include "core.glsl"

// Distance used for fog: spherical, or the larger of horizontal and vertical distance.
float enigmaFogDistance(vec3 viewPos) {
    if (fogShape == ENIGMA_FOG_SHAPE_CYLINDER) {
        vec3 playerPos = mat3(gbufferModelViewInverse) * viewPos;
        return max(length(playerPos.xz), abs(playerPos.y));
    }
    return length(viewPos);
}

// Fog amount 0..1 at `dist` blocks from the camera.
float enigmaFogFactor(float dist) {
    if (fogMode == ENIGMA_FOG_MODE_EXP) {
        return 1.0 - exp(-fogDensity * dist);
    }
    if (fogMode == ENIGMA_FOG_MODE_EXP2) {
        float d = fogDensity * dist;
        return 1.0 - exp(-d * d);
    }
    if (fogEnd <= fogStart) {
        return 0.0;
    }
    return clamp((dist - fogStart) / (fogEnd - fogStart), 0.0, 1.0);
}

vec3 enigmaApplyFog(vec3 color, vec3 viewPos) {
    return mix(color, fogColor, enigmaFogFactor(enigmaFogDistance(viewPos)));
}

#endif  // ENIGMA_FOG_GLSL
