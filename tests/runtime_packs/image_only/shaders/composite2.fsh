#version 430 core
layout(r32ui) uniform uimage2D colorimg3;
/* RENDERTARGETS: 0 */
/*
const int colortex3Format = R32UI;
*/
layout(location = 0) out vec4 out0;
void main() {
    uint v = imageLoad(colorimg3, ivec2(gl_FragCoord.xy)).r;
    out0 = vec4(float(v) / 255.0, 0.0, 0.0, 1.0);
}
