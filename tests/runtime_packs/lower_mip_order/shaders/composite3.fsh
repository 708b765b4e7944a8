#version 330 core
// Still in the same frame, the levels are there: an explicit level is lowered, texture() would not be.
uniform sampler2D colortex1;
uniform sampler2D colortex0;
in vec2 texcoord;
/* RENDERTARGETS: 3 */
layout(location = 0) out vec4 color;
void main() {
    color = vec4(textureLod(colortex1, texcoord, 2.0).r, texelFetch(colortex0, ivec2(gl_FragCoord.xy), 0).g, 0.0, 1.0);
}
