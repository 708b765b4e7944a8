// fog.glsl: distances through air or water -> fogged colours (border fog in air, squared-exponential
// wavelength-dependent fog underwater).

#include "/include/core.glsl"
#include "/include/settings.glsl"

// Underwater extinction per block for red, green and blue: red light dies within a few blocks, blue
// carries furthest, so distant things sink into blue-green.
const vec3 UNDERWATER_EXTINCTION = vec3(0.060, 0.030, 0.022);

// Colour of the water volume when lit by full daylight from above (linear HDR).
const vec3 UNDERWATER_FOG_COLOR = vec3(0.012, 0.075, 0.150);

// Fraction of colour that survives `dist` blocks of water, per channel: exp(-(k d)^2). The square
// keeps nearby things clear and then closes in quickly, like a murky lake rather than thin haze.
vec3 underwaterTransmittance(float dist) {
    vec3 kd = UNDERWATER_EXTINCTION * UNDERWATER_FOG_DENSITY * max(dist, 0.0);
    return exp(-kd * kd);
}

// Underwater fog over `color` (linear HDR) seen through `dist` blocks of water, the volume lit by
// `light` (0..1: sky light reaching the eye times daylight). The mix happens on square roots, a
// cheap gamma space, which lets the tint bite into midtones harder than a linear mix would.
vec3 applyUnderwaterFog(vec3 color, float dist, float light) {
    vec3 t = underwaterTransmittance(dist);
    vec3 fog = UNDERWATER_FOG_COLOR * (0.08 + 0.92 * clamp(light, 0.0, 1.0));
    vec3 g = mix(sqrt(fog), sqrt(max(color, vec3(0.0))), t);
    return g * g;
}

// Distance fog amount 0..1 at `dist` blocks, for terrain (deferred1) and water alike, so water and
// the shore behind it fade together: from DISTANCE_FOG_START of the render distance (less in rain) to all
// of it, squared so the onset is gentle.
const float DISTANCE_FOG_START = 0.55;
const float DISTANCE_FOG_START_RAIN = 0.2;

float distanceFogAmount(float dist) {
    float start = mix(DISTANCE_FOG_START, DISTANCE_FOG_START_RAIN, rainStrength) * far;
    float amount = smoothstep(start, far, dist);
    return amount * amount;
}
