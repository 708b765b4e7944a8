#version 330 core
in vec4 tint;
/* RENDERTARGETS: 0,4 */
layout(location = 0) out vec4 color;
layout(location = 1) out vec4 normal;
void main() {
    color = tint;
    normal = vec4(0.5, 1.0, 0.5, 1.0);
}
