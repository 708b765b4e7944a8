#version 330 core
// Water, sand and glass (IDs 10, 11, 12) in pure red, green and blue; every other block grey.
// Cutout blocks keep their alpha test, so grass tufts stay as thin as the game draws them.
uniform sampler2D gtexture;
uniform float alphaTestRef;
in vec2 texCoord;
flat in int blockId;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    if (texture(gtexture, texCoord).a <= alphaTestRef && alphaTestRef > 0.0) {
        discard;
    }
    vec3 color = vec3(0.5);
    if (blockId == 10) color = vec3(1.0, 0.0, 0.0);
    if (blockId == 11) color = vec3(0.0, 1.0, 0.0);
    if (blockId == 12) color = vec3(0.0, 0.0, 1.0);
    out0 = vec4(color, 1.0);
}
