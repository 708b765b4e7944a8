#version 330 core
// gbuffers_terrain (fragment): the G-buffer of solid and cutout blocks (include/rt_formats.glsl):
// albedo, view-space normal with the material mask, and lightmap, vertex AO and emission. Cutout
// texels are dropped through `alphaTestRef` (0.1 in the cutout pass, 0 for solid blocks).

#define ENIGMA_USE_GTEXTURE
#include "/include/settings.glsl"
#include "/include/core.glsl"
#include "/include/rt_formats.glsl"
#include "/lib/common.glsl"

in vec2 texCoord;
in vec3 tint;
in vec3 viewNormal;
in vec3 lightLevels;
in float emission;
flat in float mask;

/* RENDERTARGETS: 1,2,3 */
layout(location = 0) out vec4 outAlbedo;
layout(location = 1) out vec4 outNormal;
layout(location = 2) out vec4 outLight;

void main() {
    vec4 albedo = texture(gtexture, texCoord);
    if (albedo.a <= alphaTestRef) {
        discard;
    }
    // Cutout planes are seen from both sides: light the side that faces the camera.
    vec3 normal = enigmaSafeNormalize(viewNormal) * (gl_FrontFacing ? 1.0 : -1.0);
    outAlbedo = vec4(saturate(albedo.rgb * tint), 1.0);
    outNormal = vec4(normal, mask);
    outLight = vec4(lightLevels, emission);
}
