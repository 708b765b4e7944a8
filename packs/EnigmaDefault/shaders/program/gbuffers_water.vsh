#version 330 core
// gbuffers_water (vertex): translucent blocks (water, glass, ice) with the positions and normals the
// fragment stage needs for waves, reflections and depth-based transparency.

#include "/include/core.glsl"
#include "/lib/common.glsl"

out vec2 texCoord;
out vec2 lightCoord;
out vec4 tint;
out vec3 viewPos;
out vec3 playerPos;
out vec3 worldNormal;
flat out int material;

void main() {
    viewPos = enigmaViewPosition();
    gl_Position = projectionMatrix * vec4(viewPos, 1.0);
    playerPos = enigmaViewToPlayer(viewPos);
    // Chunk geometry is world-aligned, so the model normal is the world normal.
    worldNormal = vaNormal;
    texCoord = enigmaTexCoord();
    lightCoord = enigmaLightmapCoord();
    tint = vaColor;
    material = materialId(mc_Entity.x);
}
