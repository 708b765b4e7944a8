#version 330 core
// gbuffers_skytextured (vertex): textured sky objects (sun and moon).

#include "/include/core.glsl"

out vec2 texCoord;
out vec4 tint;

void main() {
    gl_Position = enigmaClipPosition();
    texCoord = enigmaTexCoord();
    tint = vaColor;
}
