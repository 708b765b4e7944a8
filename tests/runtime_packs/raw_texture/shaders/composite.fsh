#version 330 core
uniform sampler2D colortex5;
uniform sampler2D colortex6;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    // Top half: the default-filtered file; bottom half: the one whose .mcmeta turns blur off.
    vec3 c = texcoord.y > 0.5 ? texture(colortex5, texcoord).rgb : texture(colortex6, texcoord).rgb;
    out0 = vec4(c, 1.0);
}
