#version 330 core
uniform sampler2D colortex0;
uniform sampler2D depthtex1;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    float d = texture(depthtex1, texcoord).r;
    out0 = vec4(texture(colortex0, texcoord).rgb * d, 1.0);
}
