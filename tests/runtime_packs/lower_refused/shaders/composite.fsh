#version 330 core
// Derivatives: the screen-space slope of the coordinate, which only the rasterizer knows.
in vec2 texcoord;
/* RENDERTARGETS: 1 */
layout(location = 0) out vec4 slope;
void main() {
    slope = vec4(dFdx(texcoord.x) * 64.0, dFdy(texcoord.y) * 36.0, 0.0, 1.0);
}
