#version 330 core
// Writes five formats at once from the pixel position, the screen coordinate and a uniform;
// the float targets hold values outside 0..1, which an RGBA8 target clamps.
/*
const int colortex1Format = RGBA16F;
const int colortex2Format = R32F;
const int colortex3Format = RG16F;
const int colortex4Format = R11F_G11F_B10F;
const int colortex5Format = RGBA8;
*/
uniform float viewWidth;
in vec2 texcoord;
/* RENDERTARGETS: 1,2,3,4,5 */
layout(location = 0) out vec4 hdr;
layout(location = 1) out float depthLike;
layout(location = 2) out vec2 motion;
layout(location = 3) out vec3 small;
layout(location = 4) out vec4 ldr;
void main() {
    vec2 pixel = gl_FragCoord.xy;
    hdr = vec4(pixel * 37.5, texcoord.x * -3.0, 1.0);
    depthLike = pixel.x / viewWidth + texcoord.y * 1000.0;
    motion = texcoord - 0.5;
    small = vec3(texcoord * 8.0, 0.25);
    ldr = vec4(texcoord * 1.5 - 0.25, fract(pixel.x * 0.37), 1.0);
}
