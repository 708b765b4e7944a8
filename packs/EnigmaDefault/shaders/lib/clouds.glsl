// clouds.glsl: volumetric clouds, turning a view ray from the camera and the sky behind it into
// the sky seen through a ray-marched cloud layer.
//
// The layer is a slab from `cloudHeight` up CLOUD_THICKNESS blocks. Its coverage is a 2D field
// (procedural value noise drifting with the wind, thickened by rain), shaped by a height gradient
// (flat bases, rounded tops). Along the view ray CLOUD_SAMPLES steps accumulate Beer-Lambert
// extinction; at each step a short march towards the sun or moon gives self-shadowing, and a
// Henyey-Greenstein phase function makes the clouds bright around the sun (forward scattering).
// The layer fades into the sky with distance, so the horizon stays hazy rather than cut off.

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/noise.glsl"
#include "/lib/atmosphere.glsl"

const float CLOUD_THICKNESS = 48.0;
// Horizontal size of the coverage pattern's features, in blocks, and its drift in blocks a second.
const float CLOUD_SCALE = 220.0;
const vec2 CLOUD_WIND = vec2(4.0, 1.5);
// Share of the sky covered in clear weather and in full rain.
const float CLOUD_COVERAGE_CLEAR = 0.42;
const float CLOUD_COVERAGE_RAIN = 0.8;
// Extinction per block at full density; the march towards the light uses the same medium.
const float CLOUD_EXTINCTION = 0.09;
const int CLOUD_LIGHT_STEPS = 3;
const float CLOUD_LIGHT_STEP = 10.0;
// Forward-scattering asymmetry and the share of isotropic scattering mixed in.
const float CLOUD_FORWARD_G = 0.6;
const float CLOUD_ISOTROPIC = 0.35;
// Rays longer than this (blocks) see no clouds; the layer fades out well before it.
const float CLOUD_MAX_DISTANCE = 3000.0;
const float CLOUD_FADE_DISTANCE = 1600.0;

// Henyey-Greenstein phase function, normalised over the sphere.
float henyeyGreenstein(float cosTheta, float g) {
    float g2 = g * g;
    float denom = 1.0 + g2 - 2.0 * g * cosTheta;
    return (1.0 - g2) / (4.0 * PI * denom * sqrt(max(denom, 1e-4)));
}

// Cloud density at a world position (0 outside the layer).
float cloudDensity(vec3 world) {
    float h = (world.y - cloudHeight) / CLOUD_THICKNESS;
    if (h <= 0.0 || h >= 1.0) {
        return 0.0;
    }
    vec2 p = (world.xz + CLOUD_WIND * frameTimeCounter) / CLOUD_SCALE;
    float coverage = fbm3(p) * 0.8 + valueNoise(p * 3.7 + h * 0.9) * 0.2;
    float threshold = 1.0 - mix(CLOUD_COVERAGE_CLEAR, CLOUD_COVERAGE_RAIN, rainStrength);
    float body = saturate((coverage - threshold) * 4.0);
    // Height gradient: a quick rise at the base, a rounded, thinning top; thicker cover is taller.
    float top = mix(0.45, 1.0, body);
    float shape = smoothstep(0.0, 0.12, h) * (1.0 - smoothstep(top * 0.6, top, h));
    return body * shape;
}

// Light reaching a point inside the cloud from `lightDir` (world space): the cloud's own shadow.
float cloudLightTransmittance(vec3 world, vec3 lightDir) {
    float depth = 0.0;
    for (int i = 1; i <= CLOUD_LIGHT_STEPS; i++) {
        depth += cloudDensity(world + lightDir * (CLOUD_LIGHT_STEP * float(i)));
    }
    return exp(-depth * CLOUD_EXTINCTION * CLOUD_LIGHT_STEP);
}

// The sky colour `sky` seen along the unit player-space direction `dir` through the clouds;
// `noise` (0..1) jitters the march start so the steps do not band.
vec3 applyClouds(vec3 sky, vec3 dir, float noise) {
    vec3 eye = cameraPosition;
    float base = cloudHeight;
    float top = cloudHeight + CLOUD_THICKNESS;
    if (abs(dir.y) < 1e-4) {
        return sky;
    }
    // Where the ray enters and leaves the slab.
    float tBase = (base - eye.y) / dir.y;
    float tTop = (top - eye.y) / dir.y;
    float tNear = max(min(tBase, tTop), 0.0);
    float tFar = min(max(tBase, tTop), CLOUD_MAX_DISTANCE);
    if (tFar <= tNear) {
        return sky;
    }
    vec3 lightView = shadowLightDirection();
    vec3 lightDir = enigmaSafeNormalize(mat3(gbufferModelViewInverse) * lightView);
    vec3 lightColor = directIrradiance();
    vec3 ambient = skyAmbientColor();
    float phase = mix(henyeyGreenstein(dot(dir, lightDir), CLOUD_FORWARD_G), 1.0 / (4.0 * PI), CLOUD_ISOTROPIC);

    float stepLength = (tFar - tNear) / float(CLOUD_SAMPLES);
    float transmittance = 1.0;
    vec3 scattered = vec3(0.0);
    for (int i = 0; i < CLOUD_SAMPLES; i++) {
        float t = tNear + (float(i) + noise) * stepLength;
        vec3 world = eye + dir * t;
        float density = cloudDensity(world);
        if (density <= 0.0) {
            continue;
        }
        float h = (world.y - base) / CLOUD_THICKNESS;
        float extinction = density * CLOUD_EXTINCTION;
        float stepTransmittance = exp(-extinction * stepLength);
        // Sun or moon light scattered here, plus sky light, brighter towards the cloud tops.
        vec3 light = lightColor * cloudLightTransmittance(world, lightDir) * phase * 4.0 * PI * 0.25;
        light += ambient * mix(0.35, 0.9, h);
        // Energy-conserving integration of the step (in-scattering over the step's extinction).
        scattered += transmittance * light * (1.0 - stepTransmittance);
        transmittance *= stepTransmittance;
        if (transmittance < 0.01) {
            break;
        }
    }
    float fade = exp(-tNear / CLOUD_FADE_DISTANCE);
    transmittance = mix(1.0, transmittance, fade);
    scattered *= fade;
    return sky * transmittance + scattered;
}
