#version 330 core
// Samples the shadow map, which makes the build schedule the shadow pass (the engine's `shadow`).
uniform sampler2D shadowtex0;
uniform sampler2D shadowcolor0;
uniform sampler2D depthtex1;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(texture(shadowtex0, texcoord).r, texture(shadowcolor0, texcoord).g, texture(depthtex1, texcoord).r, 1.0);
}
