// lighting.glsl: forward lighting for the engine programs, turning lightmap coordinates and the
// time of day into a light colour.
//
// Computed analytically so the terminal programs never depend on a lightmap texture; define
// ENIGMA_USE_LIGHTMAP before including core.glsl to read the runtime's `lightmap` instead.

#ifndef ENIGMA_LIGHTING_GLSL
#define ENIGMA_LIGHTING_GLSL

#include "core.glsl"

// Light colour of torches and other block light sources.
const vec3 ENIGMA_BLOCK_LIGHT_COLOR = vec3(1.0, 0.85, 0.65);
// Sky light colour at midnight (the moon); noon is white.
const vec3 ENIGMA_NIGHT_SKY_LIGHT = vec3(0.06, 0.07, 0.12);
// Floor so unlit caves stay barely visible, like vanilla at the lowest brightness setting.
const float ENIGMA_MIN_LIGHT = 0.03;

// Sky brightness over the day, from `worldTime` the way vanilla computes it: 1 at noon, 0 at
// midnight, lowered by rain and thunder.
float enigmaDaylight() {
    float dayFraction = fract(float(worldTime) / float(ENIGMA_TICKS_PER_DAY) - 0.25);
    // Vanilla eases the celestial angle so mornings and evenings pass faster.
    float celestial = (dayFraction * 2.0 + (0.5 - cos(dayFraction * PI) * 0.5)) / 3.0;
    float daylight = clamp(cos(celestial * TAU) * 2.0 + 0.5, 0.0, 1.0);
    daylight *= 1.0 - rainStrength * 0.3125;
    daylight *= 1.0 - thunderStrength * 0.3125;
    return daylight;
}

// Light reaching a surface with lightmap coordinate `lightCoord` (from enigmaLightmapCoord).
vec3 enigmaLightmapTerm(vec2 lightCoord) {
#ifdef ENIGMA_USE_LIGHTMAP
    vec3 light = texture(lightmap, lightCoord).rgb;
#else
    // Back from texel centres (0.5..15.5) / 16 to light levels 0..1.
    vec2 level = clamp((lightCoord * 16.0 - 0.5) / 15.0, 0.0, 1.0);
    // Vanilla's brightness curve: level 15 is full, level 7 about a fifth.
    vec2 brightness = level / (4.0 - 3.0 * level);
    vec3 skyLight = mix(ENIGMA_NIGHT_SKY_LIGHT, vec3(1.0), enigmaDaylight());
    vec3 light = brightness.x * ENIGMA_BLOCK_LIGHT_COLOR + brightness.y * skyLight + ambientLight;
#endif
    light = mix(light, vec3(1.0), nightVision * 0.5);
    light *= 1.0 - 0.9 * max(blindness, darknessFactor);
    return clamp(light, vec3(ENIGMA_MIN_LIGHT), vec3(1.0));
}

#endif  // ENIGMA_LIGHTING_GLSL
