#version 330 core
// shadow (vertex): every shadow caster seen from the sun or moon, written into the distorted
// shadow map (lib/shadow.glsl). In the shadow pass `modelViewMatrix` and `projectionMatrix` hold
// the shadow matrices, so the standard transform gives the undistorted clip position.

#include "/include/settings.glsl"
#include "/include/core.glsl"
#include "/lib/common.glsl"
#include "/lib/shadow.glsl"

out vec2 texCoord;
out vec4 tint;
out vec3 worldPos;
flat out int material;

void main() {
    vec4 clip = enigmaClipPosition();
    gl_Position = vec4(distortShadowClip(clip.xyz / clip.w), 1.0);
    texCoord = enigmaTexCoord();
    tint = vaColor;
    // Scene meshes are in player space, so the model position plus the camera is the world.
    worldPos = patternWorldPosition(enigmaModelPosition());
    material = materialId(mc_Entity.x);
}
