#version 330 core
// gbuffers_skybasic (vertex): the untextured sky (dome, horizon and stars).

#include "/include/core.glsl"

out vec4 tint;

void main() {
    gl_Position = enigmaClipPosition();
    tint = vaColor;
}
