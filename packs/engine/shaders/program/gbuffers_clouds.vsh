#version 330 core
// gbuffers_clouds (vertex): the vanilla cloud layer.

#include "/include/core.glsl"

out vec2 texCoord;
out vec4 tint;
out vec3 viewPos;

void main() {
    viewPos = enigmaViewPosition();
    gl_Position = projectionMatrix * vec4(viewPos, 1.0);
    texCoord = enigmaTexCoord();
    tint = vaColor;
}
