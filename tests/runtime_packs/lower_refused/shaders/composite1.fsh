#version 330 core
// discard keeps the target's previous contents on half the screen.
uniform sampler2D colortex1;
in vec2 texcoord;
/* RENDERTARGETS: 2 */
layout(location = 0) out vec4 color;
void main() {
    if (texcoord.x > 0.5) {
        discard;
    }
    color = texture(colortex1, texcoord);
}
