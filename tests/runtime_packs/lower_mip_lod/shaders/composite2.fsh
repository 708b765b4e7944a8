#version 330 core
// colortex1 has mip levels now: texture() on the screen coordinate reads level log2(4) = 2 in a
// fragment shader, which the lowering writes as textureLod. colortex2 reaches texture() through a
// function parameter and has no levels.
const bool colortex1MipmapEnabled = true;
uniform sampler2D colortex1;
uniform sampler2D colortex2;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;

vec4 pick(sampler2D source, vec2 at) {
    return texture(source, at);
}

void main() {
    vec4 levels = texture(colortex1, texcoord);
    color = vec4(levels.rg, pick(colortex2, texcoord).r, 1.0);
}
