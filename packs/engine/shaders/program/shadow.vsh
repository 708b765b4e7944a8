#version 330 core
// shadow (vertex): every shadow caster, seen from the shadow light. In the shadow pass
// `modelViewMatrix` and `projectionMatrix` hold the shadow matrices, so the standard transform
// applies unchanged; the engine does not distort the shadow map.

#include "/include/core.glsl"

out vec2 texCoord;
out vec4 tint;

void main() {
    gl_Position = enigmaClipPosition();
    texCoord = enigmaTexCoord();
    tint = vaColor;
}
