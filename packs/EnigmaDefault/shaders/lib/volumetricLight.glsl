// volumetricLight.glsl: a view ray through player space -> the sun or moon light that air (or
// water) along it scatters towards the eye, ray marched through the shadow map.
//
// Each sample asks the map two questions (shadowtex0: anything in front? shadowtex1: anything
// opaque in front?): lit by both is open light; lit only past the translucent casters is light
// that came through water or glass and takes its colour from shadowcolor1 (the colour of light
// under water). Under water only those coloured samples count, so shafts come from the surface.
//
// Needs ENIGMA_USE_SHADOWTEX0, ENIGMA_USE_SHADOWTEX1 and ENIGMA_USE_SHADOWCOLOR1 defined before
// core.glsl. With VOLUMETRIC_CLOUDS each sample also takes the cloud layer's shadow
// (`cloudShadow` from lib/clouds.glsl, so the program's stage needs `cloudtex`).

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/noise.glsl"
#include "/lib/shadow.glsl"
#include "/lib/fog.glsl"
#ifdef VOLUMETRIC_CLOUDS
#include "/lib/clouds.glsl"
#endif

// Scattering per block of air and of water: how quickly a long ray fills up with light.
const float VL_AIR_DENSITY = 0.001;
const float VL_WATER_DENSITY = 0.02;
// Rays under water stop here: further water is fog anyway.
const float VL_WATER_DISTANCE = 80.0;
// Per block of water above a sample, the share of the shaft's light lost on the way down.
const float VL_WATER_DEPTH_FALLOFF = 0.06;

// Directional modulation: a forward-scattering lobe on VdotL, so shafts show looking towards the
// light and the air does not glow looking away from it.
float vlPhase(float vDotL) {
    return pow(clamp(vDotL * 0.5 + 0.5, 0.0, 1.0), 8.0);
}

// Colour and strength of the light the shafts carry: the direct light of the sun or moon (warm at
// sunset, blue at night, dimmed by rain), lowered around noon, when shafts from a high sun would
// wash out the whole frame. Under water it is kept at full strength.
vec3 vlLightColor(bool underwater) {
    vec3 light = directIrradiance();
    if (!underwater) {
        float high = smoothstep(0.35, 0.9, sunHeight());
        light *= 1.0 - 0.75 * high;
    }
    return light;
}

// Light scattered towards the eye along the ray from the camera to `playerEnd` (player space).
// `dither` (0..1, per pixel) shifts the samples so banding turns into fine grain.
vec3 volumetricLight(vec3 playerEnd, float dither, bool underwater) {
#ifdef VOLUMETRIC_LIGHT
    float total = length(playerEnd);
    if (total < EPSILON) {
        return vec3(0.0);
    }
    vec3 dir = playerEnd / total;
    vec3 lightDir = mat3(gbufferModelViewInverse) * shadowLightDirection();
    float phase = vlPhase(dot(dir, lightDir));
    // Looking away from the light the lobe leaves nothing worth marching for.
    if (phase < 0.004) {
        return vec3(0.0);
    }
    float len = min(total, underwater ? VL_WATER_DISTANCE : shadowDistance);
    float stepLen = len / float(VL_SAMPLES);
    vec3 lit = vec3(0.0);
    for (int i = 0; i < VL_SAMPLES; i++) {
        vec3 p = dir * ((float(i) + dither) * stepLen);
        vec3 s = playerToShadowScreen(p);
        if (any(lessThan(s, vec3(0.0))) || any(greaterThan(s, vec3(1.0)))) {
            // Outside the map: open air, but nothing to colour it under water.
            float air = 1.0;
#ifdef VOLUMETRIC_CLOUDS
            air = cloudShadow(patternWorldPosition(p), lightDir);
#endif
            lit += underwater ? vec3(0.0) : vec3(air);
            continue;
        }
        float open = step(s.z, texture(shadowtex0, s.xy).r);
        float opaque = step(s.z, texture(shadowtex1, s.xy).r);
        // Only samples behind a translucent caster need its colour.
        vec3 through = vec3(0.0);
        if (opaque > open) {
            vec4 water = texture(shadowcolor1, s.xy);
            // The light's colour under the caster, focused into the caustic pattern (alpha × 2), and
            // dimmed with the depth of water above this sample: deep water gets less of the sun.
            float below = max(s.z - texture(shadowtex0, s.xy).r, 0.0) / shadowDepthPerBlock();
            through = (opaque - open) * water.rgb * (2.0 * water.a) * exp(-VL_WATER_DEPTH_FALLOFF * below);
        }
#ifdef VOLUMETRIC_CLOUDS
        // Clouds between this sample and the light: shafts through the gaps, not through bodies.
        // (Only a sample some light reaches needs the lookup.)
        if (opaque > 0.0) {
            float cloud = cloudShadow(patternWorldPosition(p), lightDir);
            open *= cloud;
            through *= cloud;
        }
#endif
        if (underwater) {
            // Light scattered far away is absorbed again on its way back to the eye: weight each
            // sample by the water's own transmittance over its distance.
            lit += through * underwaterTransmittance(length(p)) * (VL_WATER_DENSITY * stepLen);
        } else {
            lit += vec3(open) + through;
        }
    }
    if (!underwater) {
        lit *= (1.0 - exp(-VL_AIR_DENSITY * len)) / float(VL_SAMPLES);
    }
    return lit * vlLightColor(underwater) * phase;
#else
    return vec3(0.0);
#endif
}
