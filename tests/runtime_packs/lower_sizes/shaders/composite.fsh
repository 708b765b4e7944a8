#version 330 core
in vec2 texcoord;
/* RENDERTARGETS: 1,2 */
layout(location = 0) out vec4 full;
layout(location = 1) out vec4 halfRes;
void main() {
    full = vec4(texcoord, 0.5, 1.0);
    halfRes = vec4(1.0);
}
