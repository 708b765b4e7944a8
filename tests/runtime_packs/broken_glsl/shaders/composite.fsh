#version 330 core
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(undeclaredValue, 0.0, 0.0, 1.0);
}
