#version 330 core
uniform sampler2D colortex2;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;
void main() {
    color = texture(colortex2, texcoord);
}
