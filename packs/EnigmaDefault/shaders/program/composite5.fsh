#version 330 core
// composite5 (fragment): bloom from the tile atlas mixed into the HDR scene, then the Lottes
// tonemap and colour grading, leaving display-ready sRGB in colortex0.

// Settings first: whether colortex4 is sampled at all depends on BLOOM.
#include "/include/settings.glsl"
#define ENIGMA_USE_COLORTEX0
#ifdef BLOOM
#define ENIGMA_USE_COLORTEX4
#endif
#include "/include/core.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/bloom.glsl"
#include "/lib/tonemap.glsl"

in vec2 texcoord;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor;

void main() {
    vec3 color = texelFetch(colortex0, ivec2(gl_FragCoord.xy), 0).rgb;
#ifdef BLOOM
    vec3 bloom = bloomGather(colortex4, texcoord, vec2(viewWidth, viewHeight));
    // Darkness: night, rain and being shut away from the sky (eye sky light) all raise the bloom.
    float eyeSky = float(eyeBrightnessSmooth.y) / 240.0;
    float darkness = 1.0 - dayFactor() * eyeSky * (1.0 - 0.5 * rainStrength);
    color = mix(color, bloom, bloomAmount(darkness));
#endif
    outColor = vec4(tonemap(color), 1.0);
}
