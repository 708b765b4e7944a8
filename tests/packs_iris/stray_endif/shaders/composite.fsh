#version 330 core
#include "/lib/common.glsl"
uniform sampler2D colortex0;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = texture(colortex0, texcoord) * half_();
}
