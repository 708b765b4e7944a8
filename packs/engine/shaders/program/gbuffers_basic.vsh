#version 330 core
// gbuffers_basic (vertex): untextured geometry such as lines, drawn in its vertex colour.
// The root of the gbuffers fallback chain.

#include "/include/core.glsl"

out vec4 tint;

void main() {
    gl_Position = enigmaClipPosition();
    tint = vaColor;
}
