// atmosphere.glsl: an analytic sky, turning a view direction and the sun's position into linear
// HDR sky colour, and the sun's height into the colour of direct sun and moon light.
//
// Not a scattering simulation: a zenith-to-horizon gradient between day and night palettes, a
// warm band around a low sun, a darker haze below the horizon and an overcast grey in rain.
// Direct light is reddened by an air-mass term, so a low sun lights the world orange.
// All directions are unit vectors in view space.

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"

const vec3 SKY_DAY_ZENITH = vec3(0.13, 0.30, 0.78);
const vec3 SKY_DAY_HORIZON = vec3(0.52, 0.68, 0.95);
const vec3 SKY_NIGHT_ZENITH = vec3(0.0025, 0.0040, 0.0110);
const vec3 SKY_NIGHT_HORIZON = vec3(0.0070, 0.0100, 0.0200);
// Colour of the band around a low sun, and how bright it gets at its peak.
const vec3 SKY_SUNSET_COLOR = vec3(1.0, 0.33, 0.07);
const float SKY_SUNSET_BRIGHTNESS = 1.5;
// Overcast sky under full rain: the clear sky's luma times this, slightly blue.
const vec3 SKY_RAIN_TINT = vec3(0.85, 0.90, 1.0);
const float SKY_RAIN_DIM = 0.7;

// Direct light at noon, in the HDR scale of colortex0 (1.0 = diffuse white that looks white).
const float SUN_ILLUMINANCE = 3.2;
const vec3 SUN_COLOR = vec3(1.0, 0.97, 0.92);
// Per-channel optical depth of one air mass: blue is scattered out first, so low sun is red.
const vec3 AIR_EXTINCTION = vec3(0.045, 0.105, 0.25);
const vec3 MOON_ILLUMINANCE = vec3(0.07, 0.09, 0.15);

// 0 at night, 1 by day; the transition spans the sun a little below to well above the horizon.
float dayFactor() {
    return smoothstep(-0.12, 0.25, sunHeight());
}

// Peaks while the sun sits on the horizon, fading a few degrees above and below it.
float twilightFactor() {
    return exp(-pow2(sunHeight() / 0.2));
}

// Fraction of the sun's light that survives the atmosphere along its path, per channel, relative
// to the path at the zenith (so the noon sun keeps SUN_COLOR).
vec3 sunTransmittance() {
    float airMass = 1.0 / (max(sunHeight(), 0.0) + 0.12) - 1.0 / 1.12;
    return SUN_COLOR * exp(-AIR_EXTINCTION * airMass);
}

// Direct sunlight: coloured by transmittance, gone once the sun is below the horizon.
vec3 sunIrradiance() {
    return SUN_ILLUMINANCE * sunTransmittance() * smoothstep(-0.04, 0.08, sunHeight());
}

// Direct moonlight, scaled by the phase: full at moonPhase 0, nearly gone at the new moon (4).
vec3 moonIrradiance() {
    float height = dot(moonDirection(), upDirection());
    float phase = 0.5 + 0.5 * cos(float(moonPhase) * (TAU / 8.0));
    return MOON_ILLUMINANCE * mix(0.15, 1.0, phase) * smoothstep(-0.04, 0.1, height);
}

// The light that casts this frame's shadows: the sun by day, the moon by night.
vec3 directIrradiance() {
    bool sunIsLight = dot(shadowLightDirection(), sunDirection()) > 0.0;
    vec3 light = sunIsLight ? sunIrradiance() : moonIrradiance();
    return light * (1.0 - 0.85 * rainStrength);
}

// Clear or overcast sky colour seen along `viewDir`.
vec3 atmosphereColor(vec3 viewDir) {
    vec3 up = upDirection();
    float height = dot(viewDir, up);
    float above = max(height, 0.0);
    // 1 on the horizon, 0 at the zenith; the power keeps most of the dome zenith-coloured.
    float horizon = pow(1.0 - above, 4.0);
    vec3 day = mix(SKY_DAY_ZENITH, SKY_DAY_HORIZON, horizon);
    vec3 night = mix(SKY_NIGHT_ZENITH, SKY_NIGHT_HORIZON, horizon);
    float dayMix = dayFactor();
    vec3 color = mix(night, day, dayMix);

    // Sunset warmth: a band along the horizon, wrapping all round but brightest towards the sun.
    float twilight = twilightFactor() * SUNSET_WARMTH;
    float towardSun = dot(viewDir, sunDirection()) * 0.5 + 0.5;
    float band = pow(1.0 - above, 2.5) * (0.2 + 0.8 * pow(towardSun, 3.0));
    float warmth = twilight * band;
    // The band lights a dark sky too, so it is added, and it drains blue from the horizon.
    color = mix(color, color * vec3(1.0, 0.75, 0.6), saturate(warmth * 1.5));
    color += SKY_SUNSET_COLOR * SKY_SUNSET_BRIGHTNESS * warmth * (0.3 + 0.7 * dayMix);

    // Below the horizon: a darker haze, so the horizon line reads even without terrain.
    color *= mix(1.0, 0.45, smoothstep(0.0, -0.4, height));

    float grey = luma(color) * SKY_RAIN_DIM;
    color = mix(color, grey * SKY_RAIN_TINT, rainStrength * 0.85);
    return max(color, vec3(0.0));
}

// Light the open sky sheds on an upward-facing surface: the dome's average, estimated from the
// zenith and horizon colours.
vec3 skyAmbientColor() {
    vec3 up = upDirection();
    vec3 zenith = atmosphereColor(up);
    vec3 side = atmosphereColor(enigmaSafeNormalize(cross(up, vec3(1.0, 0.0, 0.0)) + up * 0.15));
    return zenith * 0.6 + side * 0.4;
}
