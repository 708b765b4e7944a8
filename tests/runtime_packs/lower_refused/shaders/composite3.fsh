#version 330 core
// Eligible and lowered: it only reads.
uniform sampler2D colortex2;
uniform sampler2D colortex3;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;
void main() {
    color = vec4(texture(colortex2, texcoord).r, texture(colortex3, texcoord).g, 0.0, 1.0);
}
