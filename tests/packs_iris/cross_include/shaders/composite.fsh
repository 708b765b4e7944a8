#version 330 core
uniform sampler2D colortex0;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
#if MC_VERSION >= 11300
const float scale = 1.0;
#include "/lib/modern.glsl"
#if MC_VERSION < 11300
const float tint = 0.25;
#include "/lib/legacy.glsl"
void main() {
    out0 = texture(colortex0, texcoord) * scale * gain * tint;
}
