#version 330 core
uniform sampler2D colortex0;
in vec2 texcoord;
/* RENDERTARGETS: 0,1 */
layout(location = 0) out vec4 out0;
layout(location = 1) out vec4 out1;
void main() {
    out0 = texture(colortex0, texcoord) * 0.5;
    out1 = vec4(1.0);
}
