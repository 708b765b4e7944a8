#version 330 core
// composite1 (fragment): volumetric light shafts and the rainbow, added to the HDR scene.

#define ENIGMA_USE_COLORTEX0
#define ENIGMA_USE_DEPTHTEX0
#define ENIGMA_USE_SHADOWTEX0
#define ENIGMA_USE_SHADOWTEX1
#define ENIGMA_USE_SHADOWCOLOR1
#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/noise.glsl"
#include "/lib/volumetricLight.glsl"
#include "/lib/rainbow.glsl"

in vec2 texcoord;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor;

void main() {
    vec3 color = texelFetch(colortex0, ivec2(gl_FragCoord.xy), 0).rgb;
    float depth = texelFetch(depthtex0, ivec2(gl_FragCoord.xy), 0).r;
    vec3 viewPos = enigmaScreenToView(vec3(texcoord, depth));
    vec3 viewDir = enigmaSafeNormalize(viewPos);
    bool underwater = isEyeInWater == ENIGMA_EYE_IN_WATER;
    // The sky has no depth: march it to the far plane.
    vec3 playerEnd = depth >= 1.0 ? mat3(gbufferModelViewInverse) * viewDir * far
                                  : enigmaViewToPlayer(viewPos);

    color += volumetricLight(playerEnd, interleavedGradientNoise(gl_FragCoord.xy), underwater) * VL_STRENGTH;

    // The bow stands in the rain far away: over the sky, and over terrain only in the distance.
    float dist = depth >= 1.0 ? far : length(viewPos);
    float behind = smoothstep(24.0, 72.0, dist);
    color += rainbowColor(viewDir) * behind * (underwater ? 0.1 : 1.0);
    outColor = vec4(color, 1.0);
}
