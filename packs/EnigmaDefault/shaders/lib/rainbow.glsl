// rainbow.glsl: a view direction, the sun and the rain -> the colour of a primary rainbow, an arc
// about 42 degrees around the anti-solar point.
//
// The bow shows only while it rains and the sun stands low (height 0.1 to 0.25 as a sine): with the
// sun higher the arc sinks below the horizon, and in a real sky the sun must shine under the clouds.

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"

// Angular radius of the bow and half its width, in degrees (red outside, violet inside).
const float RAINBOW_RADIUS = 41.5;
const float RAINBOW_HALF_WIDTH = 1.6;

// Spectral colour across the band: `t` 0 = inner (violet) edge, 1 = outer (red) edge. Three hue
// channels a third of a turn apart, each a clamped triangle wave, then a bell over the band.
vec3 rainbowSpectrum(float t) {
    float hue = (1.0 - clamp(t, 0.0, 1.0)) * 0.72;
    vec3 rgb = clamp(abs(mod(hue * 6.0 + vec3(0.0, 4.0, 2.0), 6.0) - 3.0) - 1.0, 0.0, 1.0);
    return rgb;
}

// How visible a bow is now: rain, a low sun, and no bow at noon or night.
float rainbowVisibility() {
    float h = sunHeight();
    float low = smoothstep(0.05, 0.1, h) * (1.0 - smoothstep(0.25, 0.3, h));
    return low * clamp(wetness * 1.5, 0.0, 1.0) * clamp(rainStrength * 2.0, 0.0, 1.0);
}

// The rainbow's light seen along `viewDir` (view space, unit), to add to the scene.
vec3 rainbowColor(vec3 viewDir) {
#ifdef RAINBOW
    float visibility = rainbowVisibility();
    if (visibility <= 0.0) {
        return vec3(0.0);
    }
    float cosAngle = dot(viewDir, -sunDirection());
    float angle = degrees(acos(clamp(cosAngle, -1.0, 1.0)));
    float x = (angle - RAINBOW_RADIUS) / RAINBOW_HALF_WIDTH;
    float bell = exp(-x * x * 1.5);
    if (bell < 1e-3) {
        return vec3(0.0);
    }
    vec3 spectrum = rainbowSpectrum(x * 0.5 + 0.5);
    // Sunlight reflected once inside the drops: a small share of the direct light.
    vec3 sun = sunIrradiance() / SUN_ILLUMINANCE;
    return spectrum * sun * (bell * visibility * RAINBOW_STRENGTH * 0.6);
#else
    return vec3(0.0);
#endif
}
