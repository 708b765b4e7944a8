#version 330 core
// composite (fragment): refraction of what lies behind water, then underwater fog when the eye is
// submerged.

#define ENIGMA_USE_COLORTEX0
#define ENIGMA_USE_COLORTEX5
#define ENIGMA_USE_DEPTHTEX0
#define ENIGMA_USE_DEPTHTEX1
#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/refraction.glsl"
#include "/lib/fog.glsl"

in vec2 texcoord;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor;

void main() {
    vec2 uv = refractionUv(colortex5, depthtex0, depthtex1, texcoord);
    // Unrefracted pixels are fetched exactly: a filtered read at an interpolated coordinate can
    // pick up a trace of a neighbour, and only water may change here.
    vec3 color = uv == texcoord ? texelFetch(colortex0, ivec2(gl_FragCoord.xy), 0).rgb
                                : texture(colortex0, uv).rgb;
#ifdef UNDERWATER_FOG
    if (isEyeInWater == ENIGMA_EYE_IN_WATER) {
        float depth = texture(depthtex0, texcoord).r;
        // The sky behind the surface counts as the far end of the water: it is fogged fully.
        float dist = depth >= 1.0 ? far : length(enigmaScreenToView(vec3(texcoord, depth)));
        float eyeSky = float(eyeBrightnessSmooth.y) / 240.0;
        float light = eyeSky * mix(0.08, 1.0, dayFactor());
        color = applyUnderwaterFog(color, dist, light);
    }
#endif
    outColor = vec4(color, 1.0);
}
