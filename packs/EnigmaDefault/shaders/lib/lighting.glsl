// lighting.glsl: surface lighting terms, turning normals, light and view directions, lightmap
// levels and material classes into diffuse, specular, block-light and ambient light.
//
// Diffuse is wrapped Lambert or half Lambert (DIFFUSE_MODEL); specular is normalised Blinn-Phong
// or GGX (Trowbridge-Reitz distribution, Smith-Schlick visibility, Schlick Fresnel;
// SPECULAR_MODEL). Lightmap levels are 0..1 (colortex3.rg).

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"

// Wrapped Lambert: light reaches this far past the terminator (in units of NdotL).
const float DIFFUSE_WRAP = 0.3;
// Foliage passes light through: the share of diffuse that ignores the leaf's orientation.
const float FOLIAGE_TRANSLUCENCY = 0.55;
// Reflectance at normal incidence of every non-metal in the scene.
const float DIELECTRIC_F0 = 0.04;

// Warm torch light and its brightness at light level 15.
const vec3 BLOCK_LIGHT_COLOR = vec3(1.0, 0.6, 0.3);
const float BLOCK_LIGHT_PEAK = 1.6;
// The dome's colour (atmosphere.glsl) is radiance seen in one direction; a surface gathers it from
// a whole hemisphere, and bounce light off the ground adds more.
const float SKY_AMBIENT_GAIN = 1.5;
// Ambient floor where neither sky nor block light reaches (deep caves), slightly blue.
const vec3 MIN_AMBIENT = vec3(0.010, 0.011, 0.014);
// Emissive blocks (colortex3.a) shine at this many times their albedo.
const float EMISSION_BRIGHTNESS = 4.0;

// Diffuse falloff with the angle to the light; NdotL unclamped (-1..1).
float diffuseTerm(float NdotL) {
#if DIFFUSE_MODEL == 0
    return max((NdotL + DIFFUSE_WRAP) / (1.0 + DIFFUSE_WRAP), 0.0);
#else
    float half_ = NdotL * 0.5 + 0.5;
    return half_ * half_;
#endif
}

// Diffuse for a material mask: foliage adds light from behind, independent of its normal.
float surfaceDiffuse(float NdotL, float mask) {
    float diffuse = diffuseTerm(NdotL);
    if (decodeMask(mask) == int(MASK_FOLIAGE)) {
        diffuse = mix(diffuse, 0.5 + 0.5 * abs(NdotL), FOLIAGE_TRANSLUCENCY);
    }
    return diffuse;
}

// Schlick's approximation of the Fresnel reflectance.
float fresnelSchlick(float cosTheta, float f0) {
    return f0 + (1.0 - f0) * pow5(1.0 - saturate(cosTheta));
}

// Normalised Blinn-Phong, the exponent matched to the GGX roughness (alpha = roughness^2).
float specularBlinnPhong(vec3 N, vec3 V, vec3 L, float roughness) {
    vec3 H = enigmaSafeNormalize(L + V);
    float alpha = max(roughness * roughness, 0.02);
    float shininess = max(2.0 / (alpha * alpha) - 2.0, 1.0);
    float NdotL = max(dot(N, L), 0.0);
    float normalisation = (shininess + 8.0) / (8.0 * PI);
    float fresnel = fresnelSchlick(dot(H, V), DIELECTRIC_F0);
    return pow(max(dot(N, H), 0.0), shininess) * normalisation * fresnel * NdotL;
}

// GGX microfacet specular times NdotL (the factor that multiplies the light's irradiance).
float specularGGX(vec3 N, vec3 V, vec3 L, float roughness) {
    vec3 H = enigmaSafeNormalize(L + V);
    float NdotL = max(dot(N, L), 0.0);
    float NdotV = max(dot(N, V), 1e-3);
    float NdotH = max(dot(N, H), 0.0);
    float alpha = max(roughness * roughness, 0.02);
    float a2 = alpha * alpha;
    float denom = NdotH * NdotH * (a2 - 1.0) + 1.0;
    float distribution = a2 / (PI * denom * denom);
    // Smith with Schlick's k for analytic lights: k = (roughness + 1)^2 / 8.
    float k = pow2(roughness + 1.0) / 8.0;
    float visibility = NdotL / (NdotL * (1.0 - k) + k) * NdotV / (NdotV * (1.0 - k) + k);
    float fresnel = fresnelSchlick(dot(H, V), DIELECTRIC_F0);
    return distribution * visibility * fresnel / max(4.0 * NdotV * NdotL, 1e-4) * NdotL;
}

float specularTerm(vec3 N, vec3 V, vec3 L, float roughness) {
#if SPECULAR_MODEL == 0
    return specularBlinnPhong(N, V, L, roughness);
#else
    return specularGGX(N, V, L, roughness);
#endif
}

// Perceptual roughness of a material class; rain polishes surfaces that face the open sky.
float surfaceRoughness(float mask, float wetAmount) {
    int m = decodeMask(mask);
    float roughness = m == int(MASK_FOLIAGE) ? 0.55 : (m == int(MASK_EMISSIVE) ? 0.45 : 0.8);
    return mix(roughness, 0.3, wetAmount);
}

// How wet a surface is: rain (`wetness`) on surfaces facing up under open sky.
float surfaceWetness(vec3 viewNormal, float skyLevel) {
    float up = saturate(dot(viewNormal, upDirection()));
    return wetness * smoothstep(0.85, 0.97, skyLevel) * mix(0.4, 1.0, up);
}

// Torch light at block-light level `level` (0..1): warm, falling off fast away from the source.
vec3 blockLight(float level) {
    return BLOCK_LIGHT_COLOR * BLOCK_LIGHT_PEAK * BLOCK_LIGHT_STRENGTH * pow(saturate(level), 4.0);
}

// Light from the sky dome at sky-light level `level`; `skyAmbient` from atmosphere.glsl.
vec3 skyLight(float level, vec3 skyAmbient) {
    return skyAmbient * SKY_AMBIENT_GAIN * AMBIENT_STRENGTH * pow(saturate(level), 3.0);
}

// Night vision lifts, blindness and darkness crush the ambient terms, as the engine does.
vec3 applyVisionEffects(vec3 light) {
    light = mix(light, max(light, vec3(0.35)), nightVision * 0.6);
    return light * (1.0 - 0.9 * max(blindness, darknessFactor));
}
