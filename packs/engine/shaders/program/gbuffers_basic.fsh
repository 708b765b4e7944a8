#version 330 core
// gbuffers_basic (fragment): the vertex colour, unlit.

#include "/include/core.glsl"

in vec4 tint;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor0;

void main() {
    if (tint.a < alphaTestRef) {
        discard;
    }
    outColor0 = tint;
}
