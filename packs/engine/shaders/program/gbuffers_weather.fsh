#version 330 core
// gbuffers_weather (fragment): the rain or snow texture times vertex colour, lit.

#define ENIGMA_USE_GTEXTURE
#include "/include/core.glsl"
#include "/include/lighting.glsl"

in vec2 texCoord;
in vec2 lightCoord;
in vec4 tint;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor0;

void main() {
    vec4 color = texture(gtexture, texCoord) * tint;
    if (color.a < alphaTestRef) {
        discard;
    }
    color.rgb *= enigmaLightmapTerm(lightCoord);
    outColor0 = color;
}
