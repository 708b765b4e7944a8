#version 330 core
// gbuffers_textured (fragment): albedo times vertex colour, unlit.

#define ENIGMA_USE_GTEXTURE
#include "/include/core.glsl"

in vec2 texCoord;
in vec4 tint;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor0;

void main() {
    vec4 color = texture(gtexture, texCoord) * tint;
    if (color.a < alphaTestRef) {
        discard;
    }
    outColor0 = color;
}
