#version 330 core
// A hashed pattern into five targets: random colour, alpha 0 in every fifth column, exact 0 and 1
// in every seventh row.
/*
const int colortex1Format = RGBA16F;
const int colortex2Format = RGBA16F;
const int colortex3Format = RGBA8;
const int colortex4Format = RGBA8;
const int colortex5Format = RGB8;
*/
in vec2 texcoord;
/* RENDERTARGETS: 1,2,3,4,5 */
layout(location = 0) out vec4 out1;
layout(location = 1) out vec4 out2;
layout(location = 2) out vec4 out3;
layout(location = 3) out vec4 out4;
layout(location = 4) out vec4 out5;
float hash(vec2 p) {
    return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453);
}
void main() {
    vec2 p = floor(gl_FragCoord.xy);
    vec4 c = vec4(hash(p), hash(p + 17.0), hash(p + 41.0), hash(p + 73.0));
    if (mod(p.x, 5.0) == 0.0) {
        c.a = 0.0;
    }
    if (mod(p.y, 7.0) == 0.0) {
        c = step(0.5, c);
    }
    out1 = c;
    out2 = c;
    out3 = c;
    out4 = c;
    out5 = c;
}
