#version 330 core
// A one-texel checkerboard of 0 and 1 into colortex2.
in vec2 texcoord;
/* RENDERTARGETS: 2 */
layout(location = 0) out vec4 out2;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    out2 = vec4(float((p.x + p.y) & 1), 0.0, 0.0, 1.0);
}
