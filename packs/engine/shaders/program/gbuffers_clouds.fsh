#version 330 core
// gbuffers_clouds (fragment): cloud texture times vertex colour, dimmed at night and fogged.

#define ENIGMA_USE_GTEXTURE
#include "/include/core.glsl"
#include "/include/lighting.glsl"
#include "/include/fog.glsl"

in vec2 texCoord;
in vec4 tint;
in vec3 viewPos;

// Brightness of the clouds at midnight relative to noon.
const float NIGHT_CLOUD_BRIGHTNESS = 0.1;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor0;

void main() {
    vec4 color = texture(gtexture, texCoord) * tint;
    if (color.a < alphaTestRef) {
        discard;
    }
    color.rgb *= mix(NIGHT_CLOUD_BRIGHTNESS, 1.0, enigmaDaylight());
    color.rgb = enigmaApplyFog(color.rgb, viewPos);
    outColor0 = color;
}
