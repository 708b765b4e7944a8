#version 330 core
// gbuffers_skybasic (fragment): the sky into colortex0 as linear HDR: the atmospheric gradient
// with its sunset warmth (lib/atmosphere.glsl), glare around the sun and moon
// (lib/skyGlare.glsl) and, at night, stars that turn with the sun's path.

#include "/include/settings.glsl"
#include "/include/core.glsl"
#include "/lib/common.glsl"
#include "/lib/noise.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/skyGlare.glsl"

// Star cells per unit of direction, and the share of cells holding a star.
const float STAR_GRID = 70.0;
const float STAR_DENSITY = 0.012;
const float STAR_BRIGHTNESS = 0.6;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor0;

// Direction in a frame fixed to the sun's path (in player space), so the stars wheel with it.
vec3 celestialFrame(vec3 viewDir) {
    vec3 dir = mat3(gbufferModelViewInverse) * viewDir;
    float tilt = radians(sunPathRotation);
    vec3 axis = vec3(0.0, sin(tilt), cos(tilt));
    vec3 sun = mat3(gbufferModelViewInverse) * sunDirection();
    vec3 side = cross(axis, sun);
    return vec3(dot(dir, sun), dot(dir, side), dot(dir, axis));
}

vec3 stars(vec3 viewDir) {
#ifdef STARS
    float night = 1.0 - dayFactor();
    float height = dot(viewDir, upDirection());
    float visible = night * smoothstep(-0.02, 0.2, height) * (1.0 - rainStrength);
    if (visible <= 0.0) {
        return vec3(0.0);
    }
    vec3 p = celestialFrame(viewDir) * STAR_GRID;
    vec3 cell = floor(p);
    ivec3 id = ivec3(cell);
    float chance = hash13(id);
    if (chance > STAR_DENSITY) {
        return vec3(0.0);
    }
    // A star sits somewhere in its cell, with its own size and warmth.
    vec3 centre = vec3(hash13(id + ivec3(11, 0, 0)), hash13(id + ivec3(0, 23, 0)), hash13(id + ivec3(0, 0, 37)));
    float d = length(p - cell - (0.25 + 0.5 * centre));
    float core = smoothstep(0.3, 0.0, d);
    float temperature = hash13(id + ivec3(5, 7, 9));
    vec3 color = mix(vec3(0.75, 0.85, 1.0), vec3(1.0, 0.85, 0.65), temperature);
    return color * core * STAR_BRIGHTNESS * visible * (0.4 + 0.6 * chance / STAR_DENSITY);
#else
    return vec3(0.0);
#endif
}

void main() {
    vec3 viewDir = enigmaSafeNormalize(enigmaScreenToView(vec3(enigmaScreenUV(), 1.0)));
    vec3 color = atmosphereColor(viewDir) + skyGlare(viewDir) + stars(viewDir);
    outColor0 = vec4(color, 1.0);
}
