// water.glsl: water surface helpers, turning world positions, view angles and depths into wave
// normals, Fresnel reflectance, absorption and shoreline foam.

#include "/include/core.glsl"
#include "/include/settings.glsl"

// Reflectance at normal incidence. Real water is about 0.02; the stylised look keeps at least 15 %
// so lakes always mirror some sky (the seed's floor), and Fresnel raises it towards grazing angles.
const float WATER_F0 = 0.15;

// Scattering colour of clear lake water (what a deep column looks like when lit from above), and
// how quickly a column of water hides what lies behind it, per block of thickness.
const vec3 WATER_SCATTER_COLOR = vec3(0.05, 0.22, 0.30);
const float WATER_EXTINCTION = 0.28;

// Cubic Fresnel: F0 + (1 - F0)(1 - cos)^3. A cube rather than Schlick's fifth power widens the bright
// grazing band, and the floor keeps F in [WATER_F0, 1] for every input: cosines outside 0..1 (back
// faces, unnormalised vectors) are clamped first.
float waterFresnel(float cosTheta) {
    float m = 1.0 - clamp(cosTheta, 0.0, 1.0);
    return WATER_F0 + (1.0 - WATER_F0) * (m * m * m);
}

// An integer lattice hash in 0..1: the spatial-hash primes of Teschner et al. (2003), then a
// multiply-xorshift finaliser so neighbouring cells decorrelate.
float waterHash(vec2 cell) {
    ivec2 c = ivec2(cell);
    uint n = uint(c.x) * 73856093u ^ uint(c.y) * 19349663u;
    n ^= n >> 15;
    n *= 2246822519u;
    n ^= n >> 13;
    n *= 3266489917u;
    n ^= n >> 16;
    return float(n) * (1.0 / 4294967295.0);
}

// Value noise in -1..1 with its analytic gradient: x = value, yz = d/dp. Quintic fade, so the
// gradient is continuous across cells and wave normals show no grid.
vec3 waterNoise(vec2 p) {
    vec2 i = floor(p);
    vec2 f = p - i;
    vec2 u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
    vec2 du = 30.0 * f * f * (f * (f - 2.0) + 1.0);
    float a = waterHash(i);
    float b = waterHash(i + vec2(1.0, 0.0));
    float c = waterHash(i + vec2(0.0, 1.0));
    float d = waterHash(i + vec2(1.0, 1.0));
    float k = a - b - c + d;
    float value = a + (b - a) * u.x + (c - a) * u.y + k * u.x * u.y;
    vec2 grad = du * vec2(b - a + k * u.y, c - a + k * u.x);
    return vec3(value * 2.0 - 1.0, grad * 2.0);
}

// Weight of a wave layer of spatial frequency `freq` (cycles per block) seen with a pixel footprint
// of `footprint` blocks: full while a wave spans several pixels, gone once it would shrink below
// about three, where it could only alias into sparkling noise.
float waterLayerWeight(float freq, float footprint) {
    return 1.0 - smoothstep(0.12, 0.33, freq * footprint);
}

// Gradient of the wave height field at world position `xz` and time `t` (seconds): three layers of
// rising frequency and falling amplitude, each drifting with its own wind speed and direction.
// `footprint` (blocks per pixel along the surface; 0 = full detail) fades out the layers the
// screen cannot resolve, the way a mip chain would.
vec2 waterWaveGradient(vec2 xz, float t, float footprint) {
    // Keep the argument small: frameTimeCounter runs to 3600 and world coordinates grow, and noise
    // of large arguments loses its fraction bits first.
    t = mod(t, 600.0);
    vec2 g = vec2(0.0);
    g += waterNoise(xz * 0.32 + t * vec2(0.35, 0.18)).yz * (0.32 * 0.50 * waterLayerWeight(0.32, footprint));
    g += waterNoise(xz * 0.85 + t * vec2(-0.28, 0.52)).yz * (0.85 * 0.22 * waterLayerWeight(0.85, footprint));
    g += waterNoise(xz * 2.10 + t * vec2(0.80, -0.55)).yz * (2.10 * 0.07 * waterLayerWeight(2.10, footprint));
    return g;
}

vec2 waterWaveGradient(vec2 xz, float t) {
    return waterWaveGradient(xz, t, 0.0);
}

// Blocks covered by one pixel of a surface `dist` blocks away seen at cosine `cosView` to its
// normal: the on-screen footprint, stretched by the slant.
float waterFootprint(float dist, float cosView) {
    float pixel = 2.0 * dist / max(viewHeight * gbufferProjection[1][1], 1.0);
    return pixel / max(cosView, 0.05);
}

// World-space normal of a horizontal water surface facing +y at `xz`, with `footprint` as above.
vec3 waterWaveNormal(vec2 xz, float t, float footprint) {
#ifdef WATER_WAVES
    vec2 g = waterWaveGradient(xz, t, footprint) * (0.35 * WATER_WAVE_STRENGTH);
    return normalize(vec3(-g.x, 1.0, -g.y));
#else
    return vec3(0.0, 1.0, 0.0);
#endif
}

// How much of what lies `thickness` blocks behind the surface still shows through (1 = all).
float waterTransmittance(float thickness) {
    return exp(-WATER_EXTINCTION * max(thickness, 0.0));
}

// Foam 0..1 where the water is shallow (`thickness` in blocks), broken up by drifting noise so it
// reads as froth on the shoreline instead of a band.
float waterFoam(vec2 xz, float t, float thickness) {
#ifdef WATER_FOAM
    float shore = 1.0 - smoothstep(0.0, 0.6, thickness);
    float n = waterNoise(xz * 3.0 + vec2(t * 0.4, -t * 0.3)).x * 0.5 + 0.5;
    return shore * smoothstep(0.35, 0.75, n + shore * 0.35);
#else
    return 0.0;
#endif
}

// GGX / Trowbridge-Reitz normal distribution for roughness alpha = roughness^2.
float waterGgx(float nDotH, float alpha) {
    float a2 = alpha * alpha;
    float d = nDotH * nDotH * (a2 - 1.0) + 1.0;
    return a2 / max(PI * d * d, 1e-8);
}

// Specular glint of a light of illuminance `lightColor` from view-space direction `l` on a surface
// with normal `n` seen along `v` (both unit, v points from the surface to the eye): GGX distribution,
// Fresnel, and Smith-Schlick visibility.
vec3 waterGlint(vec3 n, vec3 v, vec3 l, vec3 lightColor, float roughness) {
    float nDotL = dot(n, l);
    float nDotV = max(dot(n, v), 1e-3);
    if (nDotL <= 0.0) {
        return vec3(0.0);
    }
    vec3 h = normalize(l + v);
    float alpha = roughness * roughness;
    float d = waterGgx(max(dot(n, h), 0.0), alpha);
    float f = waterFresnel(dot(h, v));
    float k = alpha * 0.5;
    float vis = 1.0 / ((nDotL * (1.0 - k) + k) * (nDotV * (1.0 - k) + k));
    return lightColor * (d * f * vis * 0.25 * nDotL);
}
