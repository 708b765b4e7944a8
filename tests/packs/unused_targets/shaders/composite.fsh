#version 330 core
uniform sampler2D colortex0;
uniform sampler2D colortex5;  // declared, never read
uniform sampler2D colortex7;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    // colortex7 is only mentioned in this comment
    out0 = texture(colortex0, texcoord);
}
