#version 330 core
in vec2 texcoord;
/* RENDERTARGETS: 3 */
layout(location = 0) out vec4 color;
void main() {
    color = vec4(0.0, 1.0, 0.0, 0.5);
}
