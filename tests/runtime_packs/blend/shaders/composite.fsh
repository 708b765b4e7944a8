#version 330 core
in vec2 texcoord;
/* RENDERTARGETS: 1,2 */
layout(location = 0) out vec4 out1;
layout(location = 1) out vec4 out2;
void main() {
    out1 = vec4(1.0, 0.6, 0.0, 0.4);
    out2 = vec4(1.0, 0.6, 0.0, 0.4);
}
