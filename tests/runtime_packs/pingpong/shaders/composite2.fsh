#version 330 core
uniform sampler2D colortex2;
uniform sampler2D colortex3;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(texture(colortex2, texcoord).r + 0.4, texture(colortex3, texcoord).r, 0.0, 1.0);
}
