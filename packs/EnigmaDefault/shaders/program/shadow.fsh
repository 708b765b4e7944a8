#version 330 core
// shadow (fragment): depth comes from the rasteriser. shadowcolor0 gets the colour of light that
// passes the caster (water with its caustics, glass, ice; white for opaque casters, which block
// the light anyway), shadowcolor1 the colour of light under water. Cutout casters rely on
// `alphaTestRef`.

#define ENIGMA_USE_GTEXTURE
#include "/include/settings.glsl"
#include "/include/core.glsl"
#include "/include/rt_formats.glsl"
#include "/lib/common.glsl"
#include "/lib/cloudWater.glsl"

in vec2 texCoord;
in vec4 tint;
in vec3 worldPos;
flat in int material;

// Light under a water surface: blue-green, caustic ridges brighter than the troughs.
const vec3 WATER_LIGHT_COLOR = vec3(0.55, 0.85, 0.95);
const float CAUSTIC_TROUGH = 0.45;

/* RENDERTARGETS: 0,1 */
layout(location = 0) out vec4 outTint;
layout(location = 1) out vec4 outUnderwater;

void main() {
    vec4 color = texture(gtexture, texCoord) * tint;
    if (color.a <= alphaTestRef) {
        discard;
    }
    vec3 transmitted = vec3(1.0);
    vec3 underwater = vec3(1.0);
    // shadowcolor1.a: how strongly the light beneath this caster is focused, over 2 (1 = even),
    // so the light shafts under water carry the caustic pattern down into the volume.
    float focus = 0.5;
    if (material == MAT_WATER) {
        underwater = WATER_LIGHT_COLOR;
        float caustic = 1.0;
#ifdef WATER_CAUSTICS
        float pattern = causticPattern(worldPos.xz, frameTimeCounter);
        caustic = mix(CAUSTIC_TROUGH, 1.0, pattern);
        focus = mix(0.12, 1.0, pattern);
#endif
        transmitted = WATER_LIGHT_COLOR * caustic;
    } else if (material == MAT_GLASS || material == MAT_ICE) {
        // Light keeps more of its strength through clear blocks than through their texture's alpha.
        transmitted = mix(vec3(1.0), srgbToLinear(color.rgb), 0.5);
        underwater = transmitted;
    }
    outTint = vec4(transmitted, 1.0);
    outUnderwater = vec4(underwater, focus);
}
