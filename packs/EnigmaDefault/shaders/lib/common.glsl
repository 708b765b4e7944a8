// common.glsl: small shared utilities, turning block IDs into material classes and sRGB texels
// into linear colour, plus the power and luma helpers every other library uses.
//
// Depends on /include/core.glsl (constants, `enigmaLuma`) and /include/rt_formats.glsl (masks).

#include "/include/core.glsl"
#include "/include/rt_formats.glsl"

// World positions for patterns (clouds, caustics, waves): x and z wrap every WORLD_WRAP blocks.
// A float32 world position 30,000,000 blocks out (the world border) has a step of 2 blocks, so
// `playerPos + cameraPosition` would turn those patterns into blocks there. The camera's integer
// part wraps exactly as an integer (cameraPositionInt), and the fraction and the player-space
// offset stay small: the same view gives the same pattern anywhere in the world. The remainder
// keeps the sign of the coordinate, so within WORLD_WRAP blocks of the origin (both sides)
// nothing changes; 30,000,000 is a multiple of WORLD_WRAP, and crossing another multiple shifts
// the patterns once.
const int WORLD_WRAP = 10000;

int wrapWorld(int v) {
    int a = abs(v);
    int r = a - (a / WORLD_WRAP) * WORLD_WRAP;
    return v < 0 ? -r : r;
}

// The camera's world position with x and z wrapped (see WORLD_WRAP).
vec3 wrappedCameraPosition() {
    return vec3(float(wrapWorld(cameraPositionInt.x)), float(cameraPositionInt.y),
                float(wrapWorld(cameraPositionInt.z))) + cameraPositionFract;
}

// A player-space position as a wrapped world position (see WORLD_WRAP).
vec3 patternWorldPosition(vec3 playerPos) {
    return playerPos + wrappedCameraPosition();
}

// Material IDs from block.properties: the tens digit is the class, the units digit the variant.
const int MAT_STONE = 10;
const int MAT_SOIL = 11;
const int MAT_SAND = 12;
const int MAT_LEAVES = 20;
const int MAT_SHORT_GRASS = 21;
const int MAT_WATER = 30;
const int MAT_GLASS = 40;
const int MAT_ICE = 41;
const int MAT_GLOWSTONE = 50;
const int MAT_TORCH = 51;

// `mc_Entity.x` arrives as a float; -1 (unmapped) must not round to 0.
int materialId(float entity) {
    return int(floor(entity + 0.5));
}

// G-buffer mask of a material ID (rt_formats.glsl): unmapped and unknown blocks are terrain.
float materialMask(int id) {
    if (id < 10 || id >= 60) {
        return MASK_TERRAIN;
    }
    return float(id / 10);
}

float saturate(float x) {
    return clamp(x, 0.0, 1.0);
}

vec3 saturate(vec3 x) {
    return clamp(x, vec3(0.0), vec3(1.0));
}

float pow2(float x) {
    return x * x;
}

float pow4(float x) {
    float x2 = x * x;
    return x2 * x2;
}

float pow5(float x) {
    return pow4(x) * x;
}

float luma(vec3 rgb) {
    return enigmaLuma(rgb);
}

// The exact sRGB transfer function, not a 2.2 gamma: dark albedo keeps its shape.
vec3 srgbToLinear(vec3 c) {
    vec3 lo = c / 12.92;
    vec3 hi = pow((c + 0.055) / 1.055, vec3(2.4));
    return mix(lo, hi, step(vec3(0.04045), c));
}

vec3 linearToSrgb(vec3 c) {
    c = max(c, vec3(0.0));
    vec3 lo = c * 12.92;
    vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(lo, hi, step(vec3(0.0031308), c));
}

// Unit vectors of the celestial bodies and the zenith, in view space.
vec3 sunDirection() {
    return enigmaSafeNormalize(sunPosition);
}

vec3 moonDirection() {
    return enigmaSafeNormalize(moonPosition);
}

vec3 upDirection() {
    return enigmaSafeNormalize(upPosition);
}

vec3 shadowLightDirection() {
    return enigmaSafeNormalize(shadowLightPosition);
}

// Height of the sun above the horizon as a sine: 1 at the zenith, 0 on the horizon, < 0 below.
float sunHeight() {
    return dot(sunDirection(), upDirection());
}
