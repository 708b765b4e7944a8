// clouds.glsl: volumetric clouds, turning a view ray from the camera and the sky behind it into
// the sky seen through a ray-marched cloud layer, plus how much of the layer a ray crosses (the
// cloud-depth output that composite1 uses to stop light shafts and the rainbow at cloud bodies).
//
// The layer is a slab from `cloudHeight` up CLOUD_THICKNESS blocks. Its coverage is a 2D texture
// lookup (cloud-water.png: blue = cover, green = finer detail) drifting with the wind, cut by an
// 8th-power threshold so the edges are sharp and the insides flat, thickened by rain, and shaped by
// a height gradient (flat bases, rounded tops). Along the view ray CLOUD_SAMPLES steps accumulate
// Beer-Lambert extinction; at each step a short march towards the sun or moon gives self-shadowing,
// and a Henyey-Greenstein phase function makes the clouds bright around the sun (forward
// scattering). The layer fades into the sky with distance, so the horizon stays hazy.
//
// Programs that include this file need `cloudtex` bound to their stage (see lib/cloudWater.glsl).

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/cloudWater.glsl"

const float CLOUD_THICKNESS = 48.0;
// Blocks covered by one repeat of cloud-water.png (its cover channel has four features across) and
// the drift in blocks a second.
const float CLOUD_TILE = 880.0;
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
    // Kept off zero on both uses: at g = 1 looking straight along the light the lobe is a delta,
    // and (1 - g2) / denom would be 0 / 0. For |g| <= 0.99 the clamp never acts.
    float denom = max(1.0 + g2 - 2.0 * g * cosTheta, 1e-4);
    return (1.0 - g2) / (4.0 * PI * denom * sqrt(denom));
}

// How much cloud stands over world position `xz` (0 clear … 1 full body), before the height
// gradient. The texture's cover value is cut at a threshold set by the weather; above it the body
// rises as 1 - (1 - x)^8, which is steep at the edge and flat inside: crisp, stylised outlines
// instead of the soft fringe a linear ramp gives.
float cloudBody(vec2 xz) {
    vec2 uv = (xz + CLOUD_WIND * frameTimeCounter) / CLOUD_TILE;
    float cover = texture(cloudtex, uv).b * 0.82 + texture(cloudtex, uv * 2.7 + 0.31).g * 0.18;
    float threshold = 1.0 - mix(CLOUD_COVERAGE_CLEAR, CLOUD_COVERAGE_RAIN, rainStrength);
    float x = saturate((cover - threshold) / max(1.0 - threshold, 1e-3));
    float edge = 1.0 - x;
    edge *= edge;
    edge *= edge;
    edge *= edge;
    return 1.0 - edge;
}

// Cloud density at a world position (0 outside the layer).
float cloudDensity(vec3 world) {
    float h = (world.y - cloudHeight) / CLOUD_THICKNESS;
    if (h <= 0.0 || h >= 1.0) {
        return 0.0;
    }
    float body = cloudBody(world.xz);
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

// Sunlight (or moonlight) reaching world position `world` past the cloud layer above it, along
// `lightDir` (world space, unit): one lookup where the light's path crosses the layer's middle,
// with the optical depth of a full body there. Used for cloud shadows on the air (light shafts).
float cloudShadow(vec3 world, vec3 lightDir) {
    float mid = cloudHeight + CLOUD_THICKNESS * 0.5;
    if (world.y >= mid || lightDir.y < 0.02) {
        return 1.0;
    }
    float t = (mid - world.y) / lightDir.y;
    float body = cloudBody(world.xz + lightDir.xz * t);
    // A low light crosses the slab on a long slant; cap it so the shadow stays a cloud's, not a wall's.
    float path = min(CLOUD_THICKNESS * 0.6 / lightDir.y, CLOUD_THICKNESS * 3.0);
    float shadow = exp(-body * CLOUD_EXTINCTION * path);
    // Far crossings are lost in haze, as the visible layer is.
    return mix(1.0, shadow, exp(-t / CLOUD_FADE_DISTANCE));
}

// The colour `background` seen along the unit player-space direction `dir` through the clouds in
// front of it: the sky (`maxDistance` = CLOUD_MAX_DISTANCE) or geometry `maxDistance` blocks away,
// which hides the clouds behind it. `noise` (0..1) jitters the march start so the steps do not
// band. `depthInfo` receives the cloud
// depth: x = transmittance through the layer (1 = no cloud), y = the transmittance-weighted
// distance to the cloud matter in blocks (CLOUD_MAX_DISTANCE where there is none).
vec3 applyClouds(vec3 background, vec3 dir, float noise, float maxDistance, out vec2 depthInfo) {
    depthInfo = vec2(1.0, CLOUD_MAX_DISTANCE);
    vec3 eye = wrappedCameraPosition();
    float base = cloudHeight;
    float top = cloudHeight + CLOUD_THICKNESS;
    if (abs(dir.y) < 1e-4) {
        return background;
    }
    // Where the ray enters and leaves the slab.
    float tBase = (base - eye.y) / dir.y;
    float tTop = (top - eye.y) / dir.y;
    float tNear = max(min(tBase, tTop), 0.0);
    float tFar = min(max(tBase, tTop), min(maxDistance, CLOUD_MAX_DISTANCE));
    if (tFar <= tNear) {
        return background;
    }
    vec3 lightView = shadowLightDirection();
    vec3 lightDir = enigmaSafeNormalize(mat3(gbufferModelViewInverse) * lightView);
    vec3 lightColor = directIrradiance();
    vec3 ambient = skyAmbientColor();
    float phase = mix(henyeyGreenstein(dot(dir, lightDir), CLOUD_FORWARD_G), 1.0 / (4.0 * PI), CLOUD_ISOTROPIC);

    float stepLength = (tFar - tNear) / float(CLOUD_SAMPLES);
    float transmittance = 1.0;
    vec3 scattered = vec3(0.0);
    float weightedDistance = 0.0;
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
        weightedDistance += t * transmittance * (1.0 - stepTransmittance);
        transmittance *= stepTransmittance;
        if (transmittance < 0.01) {
            break;
        }
    }
    float fade = exp(-tNear / CLOUD_FADE_DISTANCE);
    float covered = 1.0 - transmittance;
    if (covered > 1e-4) {
        depthInfo.y = weightedDistance / covered;
    }
    transmittance = mix(1.0, transmittance, fade);
    depthInfo.x = transmittance;
    scattered *= fade;
    return background * transmittance + scattered;
}
