#version 330 core
// Before colortex1 has mip levels: texture() reads level 0 in any shader, so this is lowered.
uniform sampler2D colortex1;
in vec2 texcoord;
/* RENDERTARGETS: 2 */
layout(location = 0) out vec4 copy;
void main() {
    copy = texture(colortex1, texcoord);
}
