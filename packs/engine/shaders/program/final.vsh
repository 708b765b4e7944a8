#version 330 core
// final (vertex): one fullscreen triangle; `vaPosition.xy` and `vaUV0` are in 0..1 screen units.

#include "/include/core.glsl"

out vec2 texCoord;

void main() {
    gl_Position = enigmaFullscreenPosition();
    texCoord = vaUV0;
}
