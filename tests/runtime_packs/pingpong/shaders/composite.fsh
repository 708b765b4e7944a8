#version 330 core
// colortex2 starts the chain; colortex3 is a history buffer (not cleared) that grows by 0.2 a frame.
uniform sampler2D colortex3;
const bool colortex3Clear = false;
in vec2 texcoord;
/* RENDERTARGETS: 2,3 */
layout(location = 0) out vec4 out2;
layout(location = 1) out vec4 out3;
void main() {
    out2 = vec4(0.2, 0.0, 0.0, 1.0);
    out3 = vec4(texture(colortex3, texcoord).r + 0.2, 0.0, 0.0, 1.0);
}
