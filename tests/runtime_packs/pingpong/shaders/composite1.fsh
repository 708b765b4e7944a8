#version 330 core
uniform sampler2D colortex2;
in vec2 texcoord;
/* RENDERTARGETS: 2 */
layout(location = 0) out vec4 out2;
void main() {
    out2 = vec4(texture(colortex2, texcoord).r * 2.0, 0.0, 0.0, 1.0);
}
