// skyGlare.glsl: the halo of scattered light around the sun and moon, turning a view direction
// into HDR glare added on top of the sky (and of distant fog).
//
// Three lobes per body: a tight core, a halo and a wide aureole. Rain widens every lobe (lower
// exponents, lower peaks), dims the glare to SUN_GLARE_VISFACTOR of its clear-sky strength, and
// greys its colour; a low sun's glare is larger and warmer, as light crosses more air.

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"

// Lobe exponents in clear weather and under full rain, and lobe weights.
const vec3 GLARE_EXPONENT_CLEAR = vec3(1400.0, 90.0, 8.0);
const vec3 GLARE_EXPONENT_RAIN = vec3(300.0, 18.0, 2.5);
const vec3 GLARE_WEIGHT = vec3(2.0, 0.45, 0.18);
const vec3 MOON_GLARE_COLOR = vec3(0.05, 0.065, 0.1);

// Sum of the lobes at `cosAngle` from the body. A widened lobe gives up peak height for its
// width (weight times the square root of the exponent ratio), so widening spreads the glare
// rather than adding light to the sky.
float glareLobes(float cosAngle, float rain, float twilightBoost) {
    float c = max(cosAngle, 0.0);
    vec3 exponent = mix(GLARE_EXPONENT_CLEAR, GLARE_EXPONENT_RAIN, rain) / twilightBoost;
    vec3 weight = GLARE_WEIGHT * sqrt(exponent / GLARE_EXPONENT_CLEAR);
    vec3 lobes = pow(vec3(c), exponent) * weight;
    return lobes.x + lobes.y + lobes.z;
}

// Glare seen along `viewDir` (view space, unit).
vec3 skyGlare(vec3 viewDir) {
#ifdef SKY_GLARE
    float rain = rainStrength;
    float strength = SUN_GLARE_STRENGTH * mix(1.0, SUN_GLARE_VISFACTOR, rain);
    // A low sun's glare spreads: the exponents shrink by up to half at the horizon.
    float boost = 1.0 + twilightFactor();

    float sunVisible = smoothstep(-0.1, 0.04, sunHeight());
    vec3 sunColor = sunTransmittance() * (1.0 + 0.6 * twilightFactor());
    sunColor = mix(sunColor, vec3(luma(sunColor)), rain * 0.85);
    vec3 glare = sunColor * glareLobes(dot(viewDir, sunDirection()), rain, boost) * sunVisible;

    float moonVisible = smoothstep(-0.1, 0.04, dot(moonDirection(), upDirection()));
    vec3 moonColor = mix(MOON_GLARE_COLOR, vec3(luma(MOON_GLARE_COLOR)), rain * 0.85);
    glare += moonColor * glareLobes(dot(viewDir, moonDirection()), rain, 1.0) * moonVisible;
    return glare * strength;
#else
    return vec3(0.0);
#endif
}

// Sky colour with glare: what distant fog fades towards.
vec3 skyWithGlare(vec3 viewDir) {
    return atmosphereColor(viewDir) + skyGlare(viewDir);
}
