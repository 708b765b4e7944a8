// noise.glsl: procedural noise, turning pixel or world coordinates into repeatable pseudo-random
// values: interleaved gradient noise for dithering sample patterns, integer hashes, value noise
// and Vogel-disc points. (The caustics and the cloud cover come from a texture: lib/cloudWater.glsl.)
//
// Everything is computed, nothing is read from `noisetex`, so the results do not depend on the
// noise texture's size or filtering.

#include "/include/core.glsl"

// Interleaved gradient noise (Jimenez, "Next Generation Post Processing in Call of Duty:
// Advanced Warfare", 2014): a per-pixel value in [0, 1) whose neighbours differ as much as
// possible, so a pattern rotated by it looks like fine grain instead of banding.
float interleavedGradientNoise(vec2 pixel) {
    return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}

// A 32-bit integer mixer (xor-shift-multiply rounds, "lowbias32"); every input bit affects
// every output bit, which sine-based hashes do not guarantee on GPUs with low-precision `sin`.
uint hashUint(uint x) {
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

float hashToFloat(uint h) {
    return float(h >> 8u) * (1.0 / 16777216.0);
}

// Hash of an integer lattice point, in [0, 1).
float hash12(ivec2 p) {
    return hashToFloat(hashUint(uint(p.x) * 0x9e3779b9u ^ hashUint(uint(p.y))));
}

float hash13(ivec3 p) {
    return hashToFloat(hashUint(uint(p.x) * 0x9e3779b9u ^ hashUint(uint(p.y) * 0x85ebca6bu ^ hashUint(uint(p.z)))));
}

// Value noise on the unit lattice with a smooth (quintic) fade, in [0, 1).
float valueNoise(vec2 p) {
    vec2 cell = floor(p);
    vec2 f = p - cell;
    vec2 u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
    ivec2 c = ivec2(cell);
    float a = hash12(c);
    float b = hash12(c + ivec2(1, 0));
    float d = hash12(c + ivec2(0, 1));
    float e = hash12(c + ivec2(1, 1));
    return mix(mix(a, b, u.x), mix(d, e, u.x), u.y);
}

// Three octaves of value noise, normalised back to [0, 1).
float fbm3(vec2 p) {
    float sum = valueNoise(p) * 0.5714;
    sum += valueNoise(p * 2.03 + 17.3) * 0.2857;
    sum += valueNoise(p * 4.01 + 41.7) * 0.1429;
    return sum;
}

// Point `index` of `count` on a Vogel (golden-angle) spiral in the unit disc, turned by
// `rotation` radians: evenly spread for any count, and a fresh rotation per pixel hides the pattern.
vec2 vogelDisk(int index, int count, float rotation) {
    const float GOLDEN_ANGLE = 2.39996323;
    float r = sqrt((float(index) + 0.5) / float(count));
    float theta = float(index) * GOLDEN_ANGLE + rotation;
    return r * vec2(cos(theta), sin(theta));
}
