// ssr.glsl: a view-space ray from a reflecting surface -> the screen position where it meets opaque
// geometry, by an exponentially growing march against depthtex1 and a binary refinement.
//
// The depth texture is a parameter, so any pass can trace against whichever depth it may read.

#include "/include/core.glsl"
#include "/include/settings.glsl"

// First step length in blocks per block of distance from the eye, and the factor each step grows
// by: 16 steps of x1.45 reach ~1000x the first step, past any render distance.
const float SSR_FIRST_STEP = 0.012;
const float SSR_GROWTH = 1.45;

// Screen-edge fade: 1 inside, falling to 0 over the outer 8 % on each axis, so a reflection
// whose hit leaves the screen fades out instead of cutting off.
float ssrEdgeFade(vec2 uv) {
    vec2 d = abs(uv * 2.0 - 1.0);
    return 1.0 - smoothstep(0.92, 1.0, max(d.x, d.y));
}

// View position of the opaque surface seen at screen `uv`, from `depthTex`.
vec3 ssrSceneAt(sampler2D depthTex, vec2 uv, out float depth) {
    depth = texture(depthTex, uv).r;
    return enigmaScreenToView(vec3(uv, depth));
}

// March from `origin` (view space) along unit `dir`. Returns xy = hit uv, z = hit depth, w = coverage
// (0 = no hit; else the edge fade). The sky (depth 1) never counts as a hit: the sky layer of the
// reflection handles it with a cleaner gradient than the screen's sky would.
vec4 ssrTrace(sampler2D depthTex, vec3 origin, vec3 dir) {
#ifdef WATER_SSR
    // A ray towards the eye leaves the view frustum behind the camera after a few steps and cannot
    // hit anything visible: skip it.
    if (dir.z > 0.0 && origin.z + dir.z * 1000.0 > -near) {
        return vec4(0.0);
    }
    float stepLength = max(SSR_FIRST_STEP * length(origin), 0.05);
    vec3 previous = origin;
    vec3 position = origin;
    for (int i = 0; i < SSR_STEPS; i++) {
        position = previous + dir * stepLength;
        vec3 screen = enigmaViewToScreen(position);
        bool offScreen = any(lessThan(screen.xy, vec2(0.0))) || any(greaterThan(screen.xy, vec2(1.0)));
        if (offScreen || position.z > -near) {
            return vec4(0.0);
        }
        float depth;
        vec3 scene = ssrSceneAt(depthTex, screen.xy, depth);
        // View z is negative ahead: the ray is behind the surface once its z is below the scene's.
        float behind = scene.z - position.z;
        if (depth < 1.0 && behind > 0.0 && behind < stepLength * 2.0 + 0.5) {
            // Binary refinement between the last point in front and the first behind.
            vec3 front = previous;
            vec3 back = position;
            for (int j = 0; j < SSR_REFINE_STEPS; j++) {
                vec3 mid = (front + back) * 0.5;
                vec3 s = enigmaViewToScreen(mid);
                float d;
                vec3 sc = ssrSceneAt(depthTex, s.xy, d);
                if (sc.z - mid.z > 0.0) {
                    back = mid;
                } else {
                    front = mid;
                }
            }
            vec3 hit = enigmaViewToScreen(back);
            float hitDepth = texture(depthTex, hit.xy).r;
            // Depth proximity: a hit at the origin itself is the surface reflecting itself.
            if (hitDepth >= 1.0 || length(back - origin) < 0.1) {
                return vec4(0.0);
            }
            return vec4(hit.xy, hitDepth, ssrEdgeFade(hit.xy));
        }
        previous = position;
        stepLength *= SSR_GROWTH;
    }
#endif
    return vec4(0.0);
}
