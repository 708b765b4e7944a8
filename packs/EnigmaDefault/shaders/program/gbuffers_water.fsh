#version 330 core
// gbuffers_water (fragment): water with three-layer reflections, sun and moon glints, Fresnel,
// wave normals, depth-based transparency and shoreline foam; glass and ice as lit, tinted panes.
//
// Outputs: colortex0 blended over the lit scene (premultiplied so the blend composes reflection,
// scattering and what shows through in one pass), colortex2 the view normal and material mask, and
// colortex5 the water tint and mask for the composites (the last two unblended).

#define ENIGMA_USE_GTEXTURE
#define ENIGMA_USE_DEPTHTEX1
#define ENIGMA_USE_COLORTEX6
#define ENIGMA_USE_SHADOWTEX0
#define ENIGMA_USE_SHADOWTEX1
#define ENIGMA_USE_SHADOWCOLOR0
#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/common.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/skyGlare.glsl"
#include "/lib/shadow.glsl"
#include "/lib/water.glsl"
#include "/lib/reflection.glsl"
#include "/lib/fog.glsl"

in vec2 texCoord;
in vec2 lightCoord;
in vec4 tint;
in vec3 viewPos;
in vec3 playerPos;
in vec3 worldNormal;
flat in int material;

/* RENDERTARGETS: 0,2,5 */
layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outNormal;
layout(location = 2) out vec4 outWater;

// Roughness of the water surface for the glints (GGX alpha is its square).
const float WATER_ROUGHNESS = 0.14;
// Refractive index of water, for the total internal reflection seen from below.
const float WATER_IOR = 1.333;

// Light levels 0..1 back from the lightmap coordinate's texel centres.
vec2 lightLevels() {
    return clamp((lightCoord * 16.0 - 0.5) / 15.0, 0.0, 1.0);
}

// Light the water column scatters back: sky and block light, plus a share of the direct light
// (`direct`, shadowed) that enters the surface and scatters back out.
vec3 waterAmbient(vec2 levels, vec3 direct) {
    vec3 sky = skyAmbientColor() * (levels.y * levels.y);
    vec3 block = vec3(1.0, 0.72, 0.45) * (levels.x * levels.x) * 1.5;
    return sky + direct * 0.25 + block + vec3(0.004);
}

// The distance fog the deferred pass gives terrain, so the surface fades into the sky with it.
vec3 fogged(vec3 color, vec3 viewDir) {
#ifdef DISTANCE_FOG
    return mix(color, skyWithGlare(viewDir), distanceFogAmount(length(viewPos)));
#else
    return color;
#endif
}

void pane(vec2 levels, vec3 viewDir) {
    // Glass and ice: albedo lit by the ambient light, with a faint Fresnel sky sheen.
    vec4 albedo = texture(gtexture, texCoord) * tint;
    if (albedo.a < 0.01) {
        discard;
    }
    vec3 n = normalize(mat3(gbufferModelView) * worldNormal);
    vec3 color = srgbToLinear(albedo.rgb) * waterAmbient(levels, directIrradiance() * levels.y);
    float f = waterFresnel(dot(n, -viewDir)) * 0.5;
    vec3 sheen = reflectionSky(reflect(viewDir, n), levels.y);
    float alpha = clamp(albedo.a + f * (1.0 - albedo.a), 0.0, 1.0);
    color = (color * albedo.a * (1.0 - f) + sheen * f) / max(alpha, 1e-3);
    outColor = vec4(fogged(color, viewDir), alpha);
    outNormal = vec4(n, MASK_GLASS);
    outWater = vec4(0.0);
}

void main() {
    vec2 levels = lightLevels();
    vec3 viewDir = normalize(viewPos);
    if (material != MAT_WATER) {
        pane(levels, viewDir);
        return;
    }

    vec3 worldPos = patternWorldPosition(playerPos);
    float t = frameTimeCounter;
    bool top = worldNormal.y > 0.5;
    bool under = worldNormal.y < -0.5;
    vec3 nWorld = normalize(worldNormal);
    if (top || under) {
        float cosGeom = abs(dot(normalize(mat3(gbufferModelView) * worldNormal), viewDir));
        vec3 wave = waterWaveNormal(worldPos.xz, t, waterFootprint(length(viewPos), cosGeom));
        nWorld = under ? vec3(wave.x, -wave.y, wave.z) : wave;
    }
    vec3 n = normalize(mat3(gbufferModelView) * nWorld);
    vec3 v = -viewDir;
    float cosV = dot(n, v);
    if (cosV < 0.02) {
        // A wave tilted away from the eye would reflect into the water: bend it back to the view.
        n = normalize(n + v * (0.02 - cosV));
        cosV = dot(n, v);
    }
    // Direct light at the surface, shadowed by terrain and trees (the sky level stands in beyond
    // the shadow map, so caves stay dark).
    vec3 lightDir = shadowLightDirection();
    vec3 geometric = normalize(mat3(gbufferModelView) * worldNormal);
    float nDotL = dot(geometric, lightDir);
    vec3 shadow = vec3(0.0);
    if (nDotL > 0.0) {
        shadow = shadowLight(playerPos, worldNormal, nDotL, gl_FragCoord.xy, levels.y);
    }
    vec3 direct = directIrradiance() * shadow;
    vec3 light = waterAmbient(levels, direct);
    vec3 scatter = WATER_SCATTER_COLOR * light;

    vec3 rgb;
    float alpha;
    if (under) {
        // Seen from below: the surface mirrors the water volume, completely past the critical angle
        // (total internal reflection), and lets the sky through inside Snell's window.
        float sinT = WATER_IOR * sqrt(max(1.0 - cosV * cosV, 0.0));
        float f = sinT >= 1.0 ? 1.0 : waterFresnel(sqrt(1.0 - sinT * sinT));
        rgb = scatter;
        alpha = f;
    } else {
        vec3 r = reflect(viewDir, n);
        // A wave facing away can send the ray below the horizon, into the lake itself; a real ray
        // would bounce again, so lift it to the horizon rather than reflect the ground haze.
        float below = dot(r, upDirection());
        if (below < 0.0) {
            r = normalize(r - upDirection() * below);
        }
        float f = waterFresnel(cosV);
        // Choppier water (steeper wave normal) scatters screen reflections: less SSR coverage.
        float smoothness = clamp(1.0 - (1.0 - nWorld.y) * 6.0, 0.3, 1.0);
        vec3 reflection = reflectionColor(colortex6, depthtex1, viewPos, r, levels.y, smoothness);

        vec3 glint = vec3(0.0);
#ifdef WATER_GLINTS
        float open = levels.y * levels.y;
        glint += waterGlint(n, v, sunDirection(), sunIrradiance(), WATER_ROUGHNESS);
        glint += waterGlint(n, v, moonDirection(), moonIrradiance(), WATER_ROUGHNESS);
        glint *= open * (1.0 - 0.85 * rainStrength) * shadow;
#endif

        // Depth-based transparency: the water column between the surface and the opaque floor
        // (depthtex1 has no translucents) hides the floor exponentially with its length.
        float floorDepth = texelFetch(depthtex1, ivec2(gl_FragCoord.xy), 0).r;
        float thickness = 64.0;
        float vertical = 64.0;
        if (floorDepth < 1.0) {
            vec2 uv = gl_FragCoord.xy / vec2(viewWidth, viewHeight);
            vec3 floorView = enigmaScreenToView(vec3(uv, floorDepth));
            thickness = max(length(floorView) - length(viewPos), 0.0);
            vertical = max(playerPos.y - enigmaViewToPlayer(floorView).y, 0.0);
        }
        float transmitted = waterTransmittance(thickness);
        alpha = 1.0 - transmitted * (1.0 - f);
        rgb = (scatter * (1.0 - transmitted) * (1.0 - f) + reflection * f + glint) / alpha;

        float foam = waterFoam(worldPos.xz, t, vertical);
        rgb = mix(rgb, vec3(0.85) * light, foam);
        alpha = mix(alpha, 1.0, foam);
    }
    rgb = fogged(rgb, viewDir);
    // Keep the premultiplied colour inside half-float range: glints are bright, alpha can be 0.15.
    outColor = vec4(min(rgb, vec3(60000.0)), alpha);
    outNormal = vec4(n, MASK_WATER);
    outWater = vec4(WATER_SCATTER_COLOR, 1.0);
}
