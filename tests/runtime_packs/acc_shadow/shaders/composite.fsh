#version 330 core
// Shows the shadow test (and keeps colortex3 sampled, so it is allocated).
uniform sampler2D colortex3;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(texelFetch(colortex3, ivec2(gl_FragCoord.xy), 0).rrr, 1.0);
}
