#version 330 core
// gbuffers_skytextured (fragment): the sun and moon discs, added to the sky in colortex0 as
// HDR light. The sun is limb-darkened and reddened near the horizon; the moon shows its phase.

#include "/include/settings.glsl"
#include "/include/core.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"

// Angular radii, in radians: larger than the real ~0.27 degrees so the discs read at low
// resolution.
const float SUN_RADIUS = 0.022;
const float MOON_RADIUS = 0.018;
const float SUN_DISC_BRIGHTNESS = 40.0;
const vec3 MOON_DISC_COLOR = vec3(0.55, 0.6, 0.7);

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor0;

// Coverage of a disc of angular radius `radius` around `centre`, anti-aliased over ~a pixel.
float disc(vec3 viewDir, vec3 centre, float radius, out vec2 local) {
    vec3 right = enigmaSafeNormalize(cross(centre, upDirection() + vec3(1e-4, 0.0, 0.0)));
    vec3 up = cross(right, centre);
    local = vec2(dot(viewDir, right), dot(viewDir, up)) / radius;
    float angle = acos(clamp(dot(viewDir, centre), -1.0, 1.0));
    float pixel = 2.0 / max(viewHeight * gbufferProjection[1][1], 1.0);
    return 1.0 - smoothstep(radius - pixel, radius + pixel, angle);
}

void main() {
    vec3 viewDir = enigmaSafeNormalize(enigmaScreenToView(vec3(enigmaScreenUV(), 1.0)));
    vec2 local;
    vec3 color = vec3(0.0);
    if (dot(viewDir, sunDirection()) > 0.0) {
        float coverage = disc(viewDir, sunDirection(), SUN_RADIUS, local);
        // Limb darkening: the edge of the disc is cooler and dimmer than its centre.
        float mu = sqrt(max(1.0 - dot(local, local), 0.0));
        vec3 limb = mix(vec3(0.55, 0.4, 0.3), vec3(1.0), pow(mu, 0.5));
        color = sunTransmittance() * limb * SUN_DISC_BRIGHTNESS * coverage;
    } else {
        float coverage = disc(viewDir, moonDirection(), MOON_RADIUS, local);
        // Phase: a terminator sweeps across the disc, phase 0 full, 4 new.
        float phase = float(moonPhase) * (TAU / 8.0);
        float sphereZ = sqrt(max(1.0 - dot(local, local), 0.0));
        float lit = smoothstep(-0.08, 0.08, dot(vec2(local.x, sphereZ), vec2(sin(phase), cos(phase))));
        color = MOON_DISC_COLOR * mix(0.03, 1.0, lit) * coverage;
    }
    if (max(color.r, max(color.g, color.b)) <= 0.0) {
        discard;
    }
    outColor0 = vec4(color * (1.0 - rainStrength * 0.9), 1.0);
}
