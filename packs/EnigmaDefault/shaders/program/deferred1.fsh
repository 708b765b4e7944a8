#version 330 core
// deferred1 (fragment): deferred lighting of the opaque G-buffer into colortex0 as linear HDR.
// Sun or moon light (diffuse, specular) through the filtered shadow map, sky and block light from
// the lightmap, ambient occlusion (vertex AO times SSAO), emission, and distance fog towards the
// sky. Pixels without geometry (depth 1) keep the sky that gbuffers_skybasic drew, seen through
// the volumetric clouds (lib/clouds.glsl).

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
#include "/lib/noise.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/skyGlare.glsl"
#include "/lib/shadow.glsl"
#include "/lib/lighting.glsl"
#include "/lib/ssao.glsl"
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
    vec3 viewDir = enigmaSafeNormalize(viewPos);
    float dist = length(viewPos);

    vec3 albedo = srgbToLinear(texture(colortex1, texcoord).rgb);
    vec4 normalMask = texture(colortex2, texcoord);
    vec4 lightData = texture(colortex3, texcoord);
    float mask = normalMask.w;
    vec3 N = enigmaSafeNormalize(normalMask.xyz);
    vec3 V = -viewDir;
    vec3 L = shadowLightDirection();
    float NdotL = dot(N, L);
    float blockLevel = lightData.r;
    float skyLevel = lightData.g;
    float vertexAo = lightData.b;
    float emission = lightData.a;
    bool foliage = decodeMask(mask) == int(MASK_FOLIAGE);

    // Wet surfaces are darker and glossier.
    float wet = surfaceWetness(N, skyLevel);
    albedo *= mix(1.0, 0.65, wet);

    // Beyond the shadow map, trust the sky lightmap: open ground is lit, caves are not.
    float openSky = smoothstep(0.8, 0.95, skyLevel);
    vec3 shadow = vec3(openSky);
#ifdef SHADOWS
    vec3 playerNormal = mat3(gbufferModelViewInverse) * N;
    // Leaves and grass take light through themselves: bias them as if lit head-on.
    float biasNdotL = foliage ? 1.0 : NdotL;
    shadow = shadowLight(playerPos, playerNormal, biasNdotL, gl_FragCoord.xy, openSky);
#endif
    // A face turned from the light is in its own shadow, whatever the map says.
    if (!foliage) {
        shadow *= smoothstep(-0.05, 0.05, NdotL);
    }

    vec3 direct = directIrradiance() * shadow;
    vec3 diffuse = direct * surfaceDiffuse(NdotL, mask);

    vec3 specular = vec3(0.0);
#ifdef SPECULAR
    specular = direct * specularTerm(N, V, L, surfaceRoughness(mask, wet));
#endif

    float ao = vertexAo;
#ifdef SSAO
    ao *= ambientOcclusion(texcoord, enigmaLinearizeDepth(depth), interleavedGradientNoise(gl_FragCoord.xy));
#endif

    // Block light comes from nearby sources, so occlusion dims it only half as much as sky light.
    vec3 ambient = (skyLight(skyLevel, skyAmbientColor()) + MIN_AMBIENT) * ao;
#ifdef SHADOWS
    // Under water the sky's light arrives through the water and takes its colour.
    ambient *= submergedLightColor(playerPos);
#endif
    ambient += blockLight(blockLevel) * mix(1.0, ao, 0.5);
    ambient = applyVisionEffects(ambient);

    vec3 color = albedo * (diffuse + ambient) + specular;
    color += albedo * emission * EMISSION_BRIGHTNESS;

#ifdef DISTANCE_FOG
    color = mix(color, skyWithGlare(viewDir), distanceFogAmount(dist));
#endif

    color = max(color, vec3(0.0));
    // Clouds between the camera and the geometry (seen from above the layer, or a peak inside
    // it); those behind the geometry are hidden by it.
    vec2 cloudDepth = vec2(1.0, 0.0);
#ifdef VOLUMETRIC_CLOUDS
    color = applyClouds(color, enigmaSafeNormalize(playerPos), interleavedGradientNoise(gl_FragCoord.xy), dist, cloudDepth);
#endif
    writeOutputs(color, cloudDepth);
}
