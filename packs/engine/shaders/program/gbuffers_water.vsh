#version 330 core
// gbuffers_water (vertex): translucent blocks (water, stained glass, ice).

#include "/include/core.glsl"

out vec2 texCoord;
out vec2 lightCoord;
out vec4 tint;
out vec3 viewPos;

void main() {
    viewPos = enigmaViewPosition();
    gl_Position = projectionMatrix * vec4(viewPos, 1.0);
    texCoord = enigmaTexCoord();
    lightCoord = enigmaLightmapCoord();
    // Chunk geometry is world-aligned, so the model normal is the world normal.
    tint = vec4(vaColor.rgb * enigmaFaceShade(vaNormal), vaColor.a);
}
