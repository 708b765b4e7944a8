#version 330 core
// A pattern whose mip levels differ: one lit texel column in four and one row in four
// (colortex1, four times the screen).
in vec2 texcoord;
/* RENDERTARGETS: 1 */
layout(location = 0) out vec4 pattern;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    pattern = vec4(float(p.x % 4 == 0), float(p.y % 4 == 1), texcoord.x, 1.0);
}
