#version 330 core
// gbuffers_weather (vertex): rain and snow sheets.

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
