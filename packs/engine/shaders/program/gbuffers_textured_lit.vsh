#version 330 core
// gbuffers_textured_lit (vertex): lit textured geometry (the fallback of terrain, entities, items,
// particles, the hand and weather).

#include "/include/core.glsl"

out vec2 texCoord;
out vec2 lightCoord;
out vec4 tint;

void main() {
    gl_Position = enigmaClipPosition();
    texCoord = enigmaTexCoord();
    lightCoord = enigmaLightmapCoord();
    tint = vaColor;
}
