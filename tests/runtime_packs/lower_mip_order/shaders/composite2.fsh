#version 330 core
// Generates colortex1's mip chain first; texture() may now pick a level: stays a fragment pass.
const bool colortex1MipmapEnabled = true;
uniform sampler2D colortex1;
uniform sampler2D colortex2;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;
void main() {
    color = vec4(texture(colortex1, texcoord * 0.5).r, texture(colortex2, texcoord).r, 0.0, 1.0);
}
