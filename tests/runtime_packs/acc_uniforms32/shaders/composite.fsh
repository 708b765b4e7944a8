#version 330 core
// Raw uniform values into a 32-bit float target, so the test reads them back unrounded.
/*
const int colortex5Format = RGBA32F;
*/
uniform int worldTime;
uniform float sunAngle;
uniform float viewWidth;
uniform float viewHeight;
in vec2 texcoord;
/* RENDERTARGETS: 5 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(float(worldTime), sunAngle, viewWidth, viewHeight);
}
