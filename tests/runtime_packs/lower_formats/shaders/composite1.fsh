#version 330 core
// A second lowered pass reading what the first wrote: texelFetch, nearest and linear samples.
uniform sampler2D colortex1;
uniform sampler2D colortex2;
uniform sampler2D colortex3;
uniform sampler2D colortex4;
uniform sampler2D colortex5;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 a = texelFetch(colortex1, p, 0) / 2000.0;
    float b = texture(colortex2, texcoord).r / 1000.0;
    vec2 c = texture(colortex3, texcoord * 0.5 + 0.25).rg + 0.5;
    vec3 d = texture(colortex4, texcoord).rgb / 8.0;
    vec4 e = texture(colortex5, texcoord);
    color = vec4(fract(a.x + b), c.x * d.y, e.b * 0.5 + c.y * 0.5, 1.0);
}
