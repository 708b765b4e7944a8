#version 330 core
// The top (1x1) level of each filtered target, one target per fifth of the screen.
const bool colortex1MipmapEnabled = true;
const bool colortex2MipmapEnabled = true;
const bool colortex3MipmapEnabled = true;
const bool colortex4MipmapEnabled = true;
const bool colortex5MipmapEnabled = true;
uniform sampler2D colortex1;
uniform sampler2D colortex2;
uniform sampler2D colortex3;
uniform sampler2D colortex4;
uniform sampler2D colortex5;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    int band = int(texcoord.x * 5.0);
    vec4 c = textureLod(colortex1, vec2(0.5), 16.0);
    if (band == 1) c = textureLod(colortex2, vec2(0.5), 16.0);
    if (band == 2) c = textureLod(colortex3, vec2(0.5), 16.0);
    if (band == 3) c = textureLod(colortex4, vec2(0.5), 16.0);
    if (band == 4) c = textureLod(colortex5, vec2(0.5), 16.0);
    out0 = vec4(c.rgb, 1.0);
}
