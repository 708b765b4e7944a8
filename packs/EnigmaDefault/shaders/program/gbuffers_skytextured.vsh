#version 330 core
// gbuffers_skytextured (vertex): the sun and moon quads. Their discs are drawn per fragment
// from the view direction, so only the quads' coverage matters.

#include "/include/core.glsl"

void main() {
    gl_Position = enigmaClipPosition();
}
