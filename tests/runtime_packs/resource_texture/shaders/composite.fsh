#version 330 core
uniform sampler2D colortex5;
uniform sampler2D colortex6;
uniform sampler2D depthtex2;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    // Left third: the normal atlas; middle: the specular atlas (alpha shown as green); right: the sun.
    vec4 c = texcoord.x < 1.0 / 3.0 ? texture(colortex5, texcoord)
           : texcoord.x < 2.0 / 3.0 ? vec4(texture(colortex6, texcoord).rgb, 1.0) + vec4(0.0, texture(colortex6, texcoord).a, 0.0, 0.0)
           : texture(depthtex2, texcoord) + vec4(0.0, 0.0, 0.0, 0.0);
    out0 = vec4(c.rgb, 1.0);
}
