#version 330 core
// gbuffers_textured (vertex): unlit textured geometry (the fallback of sky textures, clouds,
// beacon beams, glints and glowing eyes).

#include "/include/core.glsl"

out vec2 texCoord;
out vec4 tint;

void main() {
    gl_Position = enigmaClipPosition();
    texCoord = enigmaTexCoord();
    tint = vaColor;
}
