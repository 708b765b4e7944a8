// refraction.glsl: a water pixel's screen coordinate -> the coordinate to show instead, warped by the
// wave field and validated in three stages so the warp never pulls in pixels from outside the water.

#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/water.glsl"

// Water layer thickness (blocks) at which refraction reaches full strength; shallower water bends
// light less, so the shoreline stays still.
const float REFRACTION_FULL_DEPTH = 2.5;

bool refractionIsWater(sampler2D waterTex, vec2 uv) {
    return texture(waterTex, uv).a > 0.5;
}

// The coordinate to sample the scene at for pixel `uv`. `waterTex` carries the water mask in alpha
// (colortex5), `surfaceDepth` includes the water (depthtex0), `opaqueDepth` excludes it (depthtex1).
//   1. the pixel itself must be water;
//   2. the offset shrinks with the water's thickness at the pixel;
//   3. the offset pixel must be water too, with its floor behind this pixel's surface;
// and any failed stage returns `uv` unchanged.
vec2 refractionUv(sampler2D waterTex, sampler2D surfaceDepth, sampler2D opaqueDepth, vec2 uv) {
#ifdef REFRACTION
    if (!refractionIsWater(waterTex, uv)) {
        return uv;
    }
    float surface = texture(surfaceDepth, uv).r;
    vec3 viewPos = enigmaScreenToView(vec3(uv, surface));
    vec3 worldPos = patternWorldPosition(enigmaViewToPlayer(viewPos));
    float dist = length(viewPos);
    // Noise that lives on the water (world xz, animated), not on the screen, so the warp moves with
    // the surface as the camera turns. Scaled by the projection's focal length (narrow FOV magnifies
    // the same world offset) and by 1 / distance (far water would swim).
    vec2 g = waterWaveGradient(worldPos.xz, frameTimeCounter, waterFootprint(dist, 1.0));
    vec2 offset = g * (REFRACTION_STRENGTH * 0.35 * gbufferProjection[1][1] / (dist + 4.0));
    offset.x /= max(aspectRatio, 1e-3);

    float floorDist = enigmaLinearizeDepth(texture(opaqueDepth, uv).r);
    float thickness = floorDist - enigmaLinearizeDepth(surface);
    offset *= clamp(thickness / REFRACTION_FULL_DEPTH, 0.0, 1.0);

    vec2 moved = clamp(uv + offset, vec2(0.0), vec2(1.0));
    if (!refractionIsWater(waterTex, moved)) {
        return uv;
    }
    if (enigmaLinearizeDepth(texture(opaqueDepth, moved).r) < enigmaLinearizeDepth(surface)) {
        return uv;
    }
    return moved;
#else
    return uv;
#endif
}
