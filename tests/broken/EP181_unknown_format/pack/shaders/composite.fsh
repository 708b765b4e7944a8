#version 330 core
/*
const int colortex0Format = RGBA17F;
*/
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 c;
void main() { c = vec4(1.0); }
