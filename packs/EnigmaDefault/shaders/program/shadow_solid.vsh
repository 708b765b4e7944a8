#version 330 core
// shadow_solid (vertex): opaque casters into the distorted shadow map. Only the position matters:
// an opaque block blocks all light, so shadow_solid.fsh needs no texture, tint or material.

#include "/include/settings.glsl"
#include "/include/core.glsl"
#include "/lib/shadow.glsl"

void main() {
    vec4 clip = enigmaClipPosition();
    gl_Position = vec4(distortShadowClip(clip.xyz / clip.w), 1.0);
}
