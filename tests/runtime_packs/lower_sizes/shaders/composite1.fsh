#version 330 core
uniform sampler2D colortex1;
in vec2 texcoord;
/* RENDERTARGETS: 2 */
layout(location = 0) out vec4 halfRes;
void main() {
    halfRes = vec4(texcoord.yx, gl_FragCoord.x / 64.0, 1.0) + texture(colortex1, texcoord) * 0.25;
}
