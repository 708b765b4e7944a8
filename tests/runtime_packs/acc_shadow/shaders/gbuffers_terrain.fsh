#version 330 core
// colortex3 = (lit, face normal): the shadow test against shadowtex0, one texel and no filtering
// (PCF-less), a face turned away from the light counting as shadowed; the normal (zero where no
// terrain was drawn) lets the test start its CPU rays just outside the surface.
/*
const int colortex3Format = RGBA16F;
const int shadowMapResolution = 2048;
const float shadowDistance = 64.0;
const float sunPathRotation = 25.0;
*/
uniform sampler2D shadowtex0;
uniform mat4 shadowModelViewInverse;
in vec4 shadowClip;
in vec3 worldNormal;
/* RENDERTARGETS: 3 */
layout(location = 0) out vec4 out0;
void main() {
    // The shadow camera looks down its -Z axis, so +Z of shadow view space points at the light.
    vec3 toLight = normalize((shadowModelViewInverse * vec4(0.0, 0.0, 1.0, 0.0)).xyz);
    float facing = dot(normalize(worldNormal), toLight);
    vec3 s = shadowClip.xyz / shadowClip.w * 0.5 + 0.5;
    ivec2 size = textureSize(shadowtex0, 0);
    ivec2 texel = clamp(ivec2(s.xy * vec2(size)), ivec2(0), size - 1);
    float stored = texelFetch(shadowtex0, texel, 0).r;
    // A 50th of a block of depth slack (the depth range is 256 blocks).
    float lit = (facing > 0.0 && s.z - 0.02 / 256.0 <= stored) ? 1.0 : 0.0;
    out0 = vec4(lit, worldNormal);
}
