#version 330 core
// With mipmaps generated before this pass, the coarsest level is the checkerboard's mean, 0.5.
uniform sampler2D colortex2;
const bool colortex2MipmapEnabled = true;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(textureLod(colortex2, texcoord, 16.0).r, texture(colortex2, texcoord).r, 0.0, 1.0);
}
