#version 330 core
// deferred1, potato sub-bundle (fragment): the cheapest deferred lighting, for weak GPUs. Select
// it with `--sub-bundle potato` (or `sub_bundle: potato` in shaderbundle.yml); it overrides
// program/deferred1.fsh and keeps its G-buffer contract. Against the full program it drops SSAO,
// specular, glare in the fog and the shadow filter (one tap) and uses plain Lambert diffuse;
// tinted light, fog, lightmap and emission stay, so the image keeps its look.

#include "/include/settings.glsl"
#define ENIGMA_USE_COLORTEX0
#define ENIGMA_USE_COLORTEX1
#define ENIGMA_USE_COLORTEX2
#define ENIGMA_USE_COLORTEX3
#define ENIGMA_USE_DEPTHTEX0
#ifdef SHADOWS
#define ENIGMA_USE_SHADOWTEX0
#define ENIGMA_USE_SHADOWTEX1
#define ENIGMA_USE_SHADOWCOLOR0
#define ENIGMA_USE_SHADOWCOLOR1
#endif
#include "/include/core.glsl"
#include "/include/rt_formats.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/shadow.glsl"
#include "/lib/lighting.glsl"
#include "/lib/noise.glsl"
#include "/lib/clouds.glsl"
#include "/lib/fog.glsl"

in vec2 texcoord;

// colortex6: the same lit scene again, for gbuffers_water's reflections (water blends into
// colortex0, so it must not also sample it: that would be a feedback loop). colortex7: the cloud
// depth for composite1, only while there are volumetric clouds. Every pixel of both is written
// here, so neither needs a clear.
#ifdef VOLUMETRIC_CLOUDS
/* RENDERTARGETS: 0,6,7 */
/*
const int colortex7Format = RG16F;
const bool colortex7Clear = false;
*/
#else
/* RENDERTARGETS: 0,6 */
#endif
/*
const int colortex6Format = RGBA16F;
const bool colortex6Clear = false;
*/
layout(location = 0) out vec4 outColor0;
layout(location = 1) out vec4 outScene;
#ifdef VOLUMETRIC_CLOUDS
layout(location = 2) out vec4 outCloudDepth;
#endif

void writeOutputs(vec3 color, vec2 cloudDepth) {
    outColor0 = vec4(color, 1.0);
    outScene = vec4(color, 1.0);
#ifdef VOLUMETRIC_CLOUDS
    outCloudDepth = vec4(cloudDepth, 0.0, 1.0);
#endif
}

// One shadow tap with the full program's bias, fading and sky-light fallback.
vec3 singleTapShadow(vec3 playerPos, vec3 playerNormal, float NdotL, float fallback) {
#ifdef SHADOWS
    float fade = shadowFade(playerPos);
    vec3 pos = playerToShadowScreen(shadowBiasedPosition(playerPos, playerNormal, NdotL));
    if (fade <= 0.0 || any(lessThan(pos.xy, vec2(0.0))) || any(greaterThan(pos.xy, vec2(1.0)))) {
        return vec3(fallback);
    }
    float sharpness = 1.0 / max(SHADOW_SOFT_COMPARE_BLOCKS * shadowDepthPerBlock(), EPSILON);
    return mix(vec3(fallback), shadowTap(pos.xy, pos.z, sharpness), fade);
#else
    return vec3(fallback);
#endif
}

void main() {
    vec4 sky = texture(colortex0, texcoord);
    float depth = texture(depthtex0, texcoord).r;
    if (depth >= 1.0) {
        vec2 cloudDepth = vec2(1.0, 0.0);
#ifdef VOLUMETRIC_CLOUDS
        vec3 skyDir = mat3(gbufferModelViewInverse) * enigmaSafeNormalize(enigmaScreenToView(vec3(texcoord, 1.0)));
        sky.rgb = applyClouds(sky.rgb, enigmaSafeNormalize(skyDir), interleavedGradientNoise(gl_FragCoord.xy),
                              CLOUD_MAX_DISTANCE, cloudDepth);
#endif
        writeOutputs(sky.rgb, cloudDepth);
        return;
    }
    vec3 viewPos = enigmaScreenToView(vec3(texcoord, depth));
    vec3 playerPos = enigmaViewToPlayer(viewPos);
    vec3 albedo = srgbToLinear(texture(colortex1, texcoord).rgb);
    vec4 normalMask = texture(colortex2, texcoord);
    vec4 lightData = texture(colortex3, texcoord);
    vec3 N = enigmaSafeNormalize(normalMask.xyz);
    float NdotL = dot(N, shadowLightDirection());
    bool foliage = decodeMask(normalMask.w) == int(MASK_FOLIAGE);

    float openSky = smoothstep(0.8, 0.95, lightData.g);
    vec3 shadow = singleTapShadow(playerPos, mat3(gbufferModelViewInverse) * N, foliage ? 1.0 : NdotL, openSky);
    float diffuse = foliage ? 0.5 + 0.5 * abs(NdotL) : max(NdotL, 0.0);
    vec3 direct = directIrradiance() * shadow * diffuse;

    vec3 ambient = (skyLight(lightData.g, skyAmbientColor()) + MIN_AMBIENT) * lightData.b;
#ifdef SHADOWS
    ambient *= submergedLightColor(playerPos);
#endif
    ambient += blockLight(lightData.r);
    ambient = applyVisionEffects(ambient);
    vec3 color = albedo * (direct + ambient + lightData.a * EMISSION_BRIGHTNESS);

#ifdef DISTANCE_FOG
    color = mix(color, atmosphereColor(enigmaSafeNormalize(viewPos)), distanceFogAmount(length(viewPos)));
#endif
    color = max(color, vec3(0.0));
    // Clouds between the camera and the geometry (seen from above the layer, or a peak inside
    // it); those behind the geometry are hidden by it.
    vec2 cloudDepth = vec2(1.0, 0.0);
#ifdef VOLUMETRIC_CLOUDS
    color = applyClouds(color, enigmaSafeNormalize(playerPos), interleavedGradientNoise(gl_FragCoord.xy), length(playerPos), cloudDepth);
#endif
    writeOutputs(color, cloudDepth);
}
