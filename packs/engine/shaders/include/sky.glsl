// sky.glsl: the engine's sky, turning a view direction into a colour between `fogColor` at the
// horizon and `skyColor` overhead.

#ifndef ENIGMA_SKY_GLSL
#define ENIGMA_SKY_GLSL

#include "core.glsl"

// How far above the horizon (as the sine of the elevation) the sky reaches its zenith colour.
const float ENIGMA_SKY_GRADIENT_HEIGHT = 0.4;

vec3 enigmaSkyGradient(vec3 viewDir) {
    float elevation = dot(enigmaSafeNormalize(viewDir), enigmaSafeNormalize(upPosition));
    return mix(fogColor, skyColor, smoothstep(0.0, ENIGMA_SKY_GRADIENT_HEIGHT, elevation));
}

#ifdef ENIGMA_STAGE_FRAGMENT

// Sky colour behind the current fragment, reconstructed from the screen position so it does not
// depend on the geometry the sky is drawn with.
vec3 enigmaSkyColorAtFragment() {
    vec3 viewPos = enigmaScreenToView(vec3(enigmaScreenUV(), 1.0));
    return enigmaSkyGradient(viewPos);
}

#endif  // ENIGMA_STAGE_FRAGMENT

#endif  // ENIGMA_SKY_GLSL
