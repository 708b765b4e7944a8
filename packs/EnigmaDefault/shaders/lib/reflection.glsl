// reflection.glsl: a reflected view ray -> a reflection colour, from three layers blended by
// priority: screen-space ray march (near), mirrored-image reprojection (mid), procedural sky (far).
//
// Each layer returns a colour and a coverage alpha; a layer shows where it covers, and what it leaves
// uncovered falls through to the layer below: SSR over the mirrored image over the sky.

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/ssr.glsl"

// Distance (blocks) at which the mirrored-image layer assumes reflected scenery stands: its parallax
// is computed for that distance, and its fog fades the layer out over a few times it.
const float MIRROR_DISTANCE = 48.0;

// Layer 3: the sky in view direction `dir` (unit, view space), from the pack's atmosphere: the
// zenith-to-horizon gradient, sunset warmth on the horizon and the darker haze below it (where a
// reflection sees the far shore). `skyLight` (0..1, the lightmap's sky level) takes it away in
// caves and under roofs; squared, as sky light falls off faster than the level suggests.
vec3 reflectionSky(vec3 dir, float skyLight) {
    return atmosphereColor(dir) * (skyLight * skyLight);
}

// Layer 2: the reflected direction projected to the screen as if the scenery stood MIRROR_DISTANCE
// away; the on-screen colour there is a fair mirror image of distant shores. Where that lands on
// sky, the sky is at infinity and the pure direction is projected instead: the screen's own sky
// (with its clouds and glare) then mirrors exactly. Coverage falls off at the screen edge (8th
// power), with distance for scenery, and is 0 when the projection lands behind the camera.
vec3 reflectionMirror(sampler2D sceneTex, sampler2D depthTex, vec3 viewPos, vec3 dir, out float coverage) {
    coverage = 0.0;
#ifdef WATER_MIRROR_REFLECTION
    // Parallax: the point is placed along the ray from the surface, not from the eye, so scenery
    // reflected by nearby water lands lower on screen than the same scenery seen directly.
    float dist = max(MIRROR_DISTANCE, length(viewPos));
    vec4 clip = gbufferProjection * vec4(viewPos + dir * dist, 1.0);
    // View-angle consistency: a reflection pointing behind the camera has nothing on screen.
    if (clip.w <= near) {
        return vec3(0.0);
    }
    vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
    float depth = texture(depthTex, uv).r;
    float fog = 1.0;
    if (depth >= 1.0) {
        vec4 skyClip = gbufferProjection * vec4(dir, 0.0);
        if (skyClip.w <= 0.0) {
            return vec3(0.0);
        }
        uv = skyClip.xy / skyClip.w * 0.5 + 0.5;
        // The sky must still be sky there, or the direction points at terrain seen from the eye.
        if (texture(depthTex, uv).r < 1.0) {
            return vec3(0.0);
        }
    } else {
        vec3 scenePos = enigmaScreenToView(vec3(uv, depth));
        // What the pixel shows must lie beyond the water surface, or it is not a reflection of it.
        if (length(scenePos) < length(viewPos)) {
            return vec3(0.0);
        }
        fog = exp(-length(scenePos - viewPos) / (MIRROR_DISTANCE * 3.0));
    }
    vec2 d = abs(uv * 2.0 - 1.0);
    float edge = max(d.x, d.y);
    if (edge >= 1.0) {
        return vec3(0.0);
    }
    coverage = clamp((1.0 - pow(edge, 8.0)) * fog, 0.0, 1.0);
    return texture(sceneTex, uv).rgb;
#else
    return vec3(0.0);
#endif
}

// The reflection colour along `dir` (unit, view space) from surface point `viewPos`: layers blended
// by priority. `smoothness` (0..1) scales the SSR coverage, so a choppy or rough surface shows more
// of the smoother lower layers. `sceneTex` is the lit opaque scene, `depthTex` its depth.
vec3 reflectionColor(sampler2D sceneTex, sampler2D depthTex, vec3 viewPos, vec3 dir, float skyLight,
                     float smoothness) {
    vec3 color = reflectionSky(dir, skyLight);
#ifdef WATER_REFLECTIONS
    float mirrorCoverage;
    vec3 mirror = reflectionMirror(sceneTex, depthTex, viewPos, dir, mirrorCoverage);
    color = mix(color, mirror, mirrorCoverage);
    vec4 hit = ssrTrace(depthTex, viewPos, dir);
    if (hit.w > 0.0) {
        color = mix(color, texture(sceneTex, hit.xy).rgb, clamp(hit.w * smoothness, 0.0, 1.0));
    }
#endif
    return color;
}
