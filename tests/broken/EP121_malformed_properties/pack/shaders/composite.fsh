#version 330 core
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 c;
void main() { c = vec4(1.0); }
