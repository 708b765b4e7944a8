// cloudWater.glsl: world coordinates -> lookups in cloud-water.png, EnigmaDefault's one noise image
// (R caustic ridges, G cloud detail, B cloud cover; made by tools/make_cloud_water.py, sampled
// linearly with repeat per its .enigmeta sidecar).
//
// The sampler is declared here once, so the clouds and the caustics can share it in one program.
// A program that includes this file needs `texture.<stage>.cloudtex` bound for its stage in
// shaders.properties (gbuffers for the shadow pass, deferred, composite).

#include "/include/core.glsl"

uniform sampler2D cloudtex;

// Blocks covered by one repeat of the caustic channel (its 8×8 cells are ~2 blocks across).
const float CAUSTIC_TILE = 16.0;

// Caustics under a water surface at world position `xz` (blocks) and time `t` (seconds): two
// frequencies of the ridge pattern drifting apart and blended, 0 (dark) to 1 (bright ridge). The
// blend keeps the network of lines moving without ever repeating exactly.
float causticPattern(vec2 xz, float t) {
    vec2 uv = xz / CAUSTIC_TILE;
    float a = texture(cloudtex, uv + vec2(t * 0.021, t * 0.013)).r;
    float b = texture(cloudtex, uv * 1.37 + vec2(-t * 0.017, t * 0.024) + 0.43).r;
    return clamp((a + b) * 0.62, 0.0, 1.0);
}
