// shadow.glsl: the distorted shadow map, turning a player-space position and normal into the
// light that reaches it from the sun or moon (0 = shadowed, 1 = lit, tinted through translucent
// casters).
//
// The shadow pass (program/shadow.vsh) writes the map through `distortShadowClip`; every reader
// goes through the same function, so the two always agree. The distortion crowds texels near the
// camera: clip position p is divided by mix(1, |p|, SHADOW_DISTORTION), which magnifies the
// centre by 1 / (1 - SHADOW_DISTORTION) and leaves the map's edge where it was. Depth is
// compressed to SHADOW_Z_SCALE of its range, which keeps the slope-dependent depth error of the
// magnified centre inside the bias.
//
// Reading needs `ENIGMA_USE_SHADOWTEX0`, `ENIGMA_USE_SHADOWTEX1` (and `ENIGMA_USE_SHADOWCOLOR0`
// for tinted light, `ENIGMA_USE_SHADOWCOLOR1` for the light colour under water) defined before
// core.glsl; without them only the geometry helpers exist.

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/noise.glsl"

// Share of the projection's depth range the map keeps.
const float SHADOW_Z_SCALE = 0.2;
// Depth difference, in blocks, over which the depth compare goes from lit to shadowed: a soft
// compare instead of a step, so a filter tap straddling an edge gives a partial value.
const float SHADOW_SOFT_COMPARE_BLOCKS = 0.25;
// Normal offset, in texels of the local map resolution, at NdotL = 1 and at grazing light.
const float SHADOW_NORMAL_BIAS_MIN = 1.2;
const float SHADOW_NORMAL_BIAS_MAX = 3.5;
// Extra offset per block of distance: far fragments are seen at lower screen resolution, so a
// texel of acne there covers more pixels.
const float SHADOW_BIAS_PER_BLOCK = 0.004;
// Rain spreads the filter and lifts the shadows: overcast light comes from everywhere.
const float SHADOW_RAIN_SOFTEN = 2.5;
const float SHADOW_RAIN_LIFT = 0.6;

// Magnification denominator at undistorted clip position `xy` (1 at the map's edge).
float shadowDistortionFactor(vec2 xy) {
    return mix(1.0, length(xy), SHADOW_DISTORTION);
}

// Shadow clip position -> the position stored in the map. Orthographic, so w stays 1.
vec3 distortShadowClip(vec3 clip) {
    return vec3(clip.xy / shadowDistortionFactor(clip.xy), clip.z * SHADOW_Z_SCALE);
}

// Player-space position -> undistorted shadow clip position.
vec3 playerToShadowClip(vec3 playerPos) {
    vec4 shadowView = shadowModelView * vec4(playerPos, 1.0);
    return (shadowProjection * shadowView).xyz;
}

// Player-space position -> (uv, depth) in the distorted map, each in 0..1.
vec3 playerToShadowScreen(vec3 playerPos) {
    return distortShadowClip(playerToShadowClip(playerPos)) * 0.5 + 0.5;
}

// World size of one shadow texel at undistorted clip position `xy`, in blocks.
float shadowTexelBlocks(vec2 xy) {
    // Half the map's width in blocks (orthographic projection: column 0 scales x by 1/half).
    float halfExtent = 1.0 / max(abs(shadowProjection[0][0]), EPSILON);
    float d = shadowDistortionFactor(xy);
    // Derivative of r / mix(1, r, k): the local magnification is (1 - k) / d^2.
    float magnification = (1.0 - SHADOW_DISTORTION) / max(d * d, EPSILON);
    return 2.0 * halfExtent / float(shadowMapResolution) / max(magnification, EPSILON);
}

// Window-depth units per block along the light direction, after the Z compression.
float shadowDepthPerBlock() {
    return 0.5 * SHADOW_Z_SCALE * abs(shadowProjection[2][2]);
}

// Shadow fade towards the shadow distance: 1 inside, 0 at and beyond `shadowDistance`.
float shadowFade(vec3 playerPos) {
    return clamp((shadowDistance - length(playerPos)) / SHADOW_FADE_BLOCKS, 0.0, 1.0);
}

// Normal-offset position for the lookup: along the surface normal by a few local texels, more
// where the light grazes the surface (NdotL near 0) and further from the camera.
vec3 shadowBiasedPosition(vec3 playerPos, vec3 playerNormal, float NdotL) {
    vec3 clip = playerToShadowClip(playerPos);
    float texel = shadowTexelBlocks(clip.xy);
    float slope = 1.0 - clamp(NdotL, 0.0, 1.0);
    float offset = texel * mix(SHADOW_NORMAL_BIAS_MIN, SHADOW_NORMAL_BIAS_MAX, slope);
    offset += length(playerPos) * SHADOW_BIAS_PER_BLOCK;
    return playerPos + playerNormal * offset;
}

#if defined(ENIGMA_USE_SHADOWTEX0) && defined(ENIGMA_USE_SHADOWTEX1)

// 1 where the stored depth is behind `depth` (lit), 0 well in front of it, soft in between.
float softDepthCompare(float stored, float depth, float sharpness) {
    return clamp((stored - depth) * sharpness + 1.0, 0.0, 1.0);
}

// Light through one map texel: full where nothing is in front, the translucent caster's colour
// where only a translucent caster is in front, none behind an opaque one.
vec3 shadowTap(vec2 uv, float depth, float sharpness) {
    float open = softDepthCompare(texture(shadowtex0, uv).r, depth, sharpness);
    float opaque = softDepthCompare(texture(shadowtex1, uv).r, depth, sharpness);
#ifdef SHADOW_COLOR
#if defined(ENIGMA_USE_SHADOWCOLOR0)
    vec3 tint = texture(shadowcolor0, uv).rgb;
    return vec3(open) + max(opaque - open, 0.0) * tint;
#endif
#endif
    return vec3(open);
}

// Filtered light at a player-space position: SHADOW_PCF_SAMPLES taps (1 = one hard tap; 2 to 16
// on a Vogel disc turned by interleaved gradient noise), widened with distance (up to twice the
// radius at the shadow distance, where each texel covers more ground and a hard edge would show
// its steps) and by rain (overcast light), lifted by rain, faded out
// over the last SHADOW_FADE_BLOCKS before the shadow distance. `fallback` is the light assumed
// beyond the map (e.g. from the sky lightmap, so caves stay dark).
vec3 shadowLight(vec3 playerPos, vec3 playerNormal, float NdotL, vec2 pixel, float fallback) {
    float fade = shadowFade(playerPos);
    if (fade <= 0.0) {
        return vec3(fallback);
    }
    vec3 biased = shadowBiasedPosition(playerPos, playerNormal, NdotL);
    vec3 clip = playerToShadowClip(biased);
    vec3 pos = distortShadowClip(clip) * 0.5 + 0.5;
    if (any(lessThan(pos.xy, vec2(0.0))) || any(greaterThan(pos.xy, vec2(1.0)))) {
        return vec3(fallback);
    }
    float sharpness = 1.0 / max(SHADOW_SOFT_COMPARE_BLOCKS * shadowDepthPerBlock(), EPSILON);
    vec3 light;
#if SHADOW_PCF_SAMPLES <= 1
    light = shadowTap(pos.xy, pos.z, sharpness);
#else
    float texelUv = 1.0 / float(shadowMapResolution);
    float distanceShare = clamp(length(playerPos) / shadowDistance, 0.0, 1.0);
    float radius = SHADOW_SOFTNESS * texelUv * (1.0 + distanceShare) * (1.0 + rainStrength * SHADOW_RAIN_SOFTEN);
    float rotation = interleavedGradientNoise(pixel) * TAU;
    light = vec3(0.0);
    for (int i = 0; i < SHADOW_PCF_SAMPLES; i++) {
        vec2 offset = vogelDisk(i, SHADOW_PCF_SAMPLES, rotation) * radius * 1.5;
        light += shadowTap(pos.xy + offset, pos.z, sharpness);
    }
    light /= float(SHADOW_PCF_SAMPLES);
#endif
    light = mix(light, vec3(1.0), rainStrength * SHADOW_RAIN_LIFT);
    return mix(vec3(fallback), light, fade);
}

// Colour of the light around a point under water or behind glass (shadowcolor1), white where no
// translucent caster lies between it and the light. One tap: it tints ambient light, which is
// soft anyway.
vec3 submergedLightColor(vec3 playerPos) {
#if defined(ENIGMA_USE_SHADOWCOLOR1) && defined(SHADOW_COLOR)
    vec3 pos = playerToShadowScreen(playerPos);
    if (any(lessThan(pos.xy, vec2(0.0))) || any(greaterThan(pos.xy, vec2(1.0)))) {
        return vec3(1.0);
    }
    float sharpness = 1.0 / max(SHADOW_SOFT_COMPARE_BLOCKS * shadowDepthPerBlock(), EPSILON);
    // A small lift keeps the surface itself from counting as covered.
    float depth = pos.z - 0.5 * shadowDepthPerBlock();
    float open = softDepthCompare(texture(shadowtex0, pos.xy).r, depth, sharpness);
    float opaque = softDepthCompare(texture(shadowtex1, pos.xy).r, depth, sharpness);
    float covered = max(opaque - open, 0.0) * shadowFade(playerPos);
    return mix(vec3(1.0), texture(shadowcolor1, pos.xy).rgb, covered);
#else
    return vec3(1.0);
#endif
}

#endif
