#version 330 core
// gbuffers_water (fragment): lit, fogged albedo whose alpha blends it over the opaque world.

#define ENIGMA_USE_GTEXTURE
#include "/include/core.glsl"
#include "/include/lighting.glsl"
#include "/include/fog.glsl"

in vec2 texCoord;
in vec2 lightCoord;
in vec4 tint;
in vec3 viewPos;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor0;

void main() {
    vec4 color = texture(gtexture, texCoord) * tint;
    if (color.a < alphaTestRef) {
        discard;
    }
    color.rgb *= enigmaLightmapTerm(lightCoord);
    color.rgb = enigmaApplyFog(color.rgb, viewPos);
    outColor0 = color;
}
