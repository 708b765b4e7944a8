#version 330 core
uniform sampler2D colortex5;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(texture(colortex5, texcoord).rgb, 1.0);
}
