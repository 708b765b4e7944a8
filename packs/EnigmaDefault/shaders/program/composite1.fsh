#version 330 core
// composite1 (fragment): volumetric light shafts and the rainbow, added to the HDR scene. With
// volumetric clouds, deferred1's cloud depth (colortex7: transmittance, distance) hides both behind
// cloud bodies, the shafts take the clouds' shadows, and a sun behind a cloud casts no bow.

#define ENIGMA_USE_COLORTEX0
#define ENIGMA_USE_DEPTHTEX0
#define ENIGMA_USE_SHADOWTEX0
#define ENIGMA_USE_SHADOWTEX1
#define ENIGMA_USE_SHADOWCOLOR1
#include "/include/settings.glsl"
#ifdef VOLUMETRIC_CLOUDS
#define ENIGMA_USE_COLORTEX7
#endif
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

    // Cloud in front of this pixel (1 = clear) and whether the sun itself shines past the clouds.
    float cloudClear = 1.0;
    float sunClear = 1.0;
#ifdef VOLUMETRIC_CLOUDS
    vec2 cloudDepth = texelFetch(colortex7, ivec2(gl_FragCoord.xy), 0).rg;
    cloudClear = cloudDepth.r;
    vec3 sunWorld = enigmaSafeNormalize(mat3(gbufferModelViewInverse) * sunDirection());
    sunClear = cloudShadow(wrappedCameraPosition(), sunWorld);
#endif

    vec3 shafts = volumetricLight(playerEnd, interleavedGradientNoise(gl_FragCoord.xy), underwater);
    // Shafts in front of a cloud body would shine through it: the cloud hides what lies behind
    // its own light (the shafts are mostly in front of it, but a bright cloud is the brighter).
    color += shafts * VL_STRENGTH * mix(1.0, cloudClear, 0.85);

    // The bow stands in the rain far away: over the sky, and over terrain only in the distance;
    // the rain that makes it falls under the clouds, so a cloud behind the drops only dims it (its
    // bright body washes the colours out), but the sun must shine past the clouds onto the rain.
    float dist = depth >= 1.0 ? far : length(viewPos);
    float behind = smoothstep(24.0, 72.0, dist);
    color += rainbowColor(viewDir) * behind * mix(0.6, 1.0, cloudClear) * mix(0.35, 1.0, sunClear) * (underwater ? 0.1 : 1.0);
    outColor = vec4(color, 1.0);
}
