#version 330 core
// gbuffers_terrain (vertex): solid and cutout blocks into the G-buffer. Separates the vertex
// colour's two factors: the mesh multiplies the biome tint by the corner's ambient occlusion.

#include "/include/core.glsl"
#include "/lib/common.glsl"

out vec2 texCoord;
out vec3 tint;
out vec3 viewNormal;
out vec3 lightLevels;  // block light, sky light, vertex AO
out float emission;
flat out float mask;

// Brightest channel of the biome tints (grass, foliage) at their greenest: a tinted vertex whose
// brightest channel reaches it is unoccluded.
const float TINT_PEAK = 0.72;

void main() {
    gl_Position = enigmaClipPosition();
    texCoord = enigmaTexCoord();
    viewNormal = enigmaViewNormal();

    vec3 color = vaColor.rgb;
    float peak = max(color.r, max(color.g, color.b));
    // Grey vertices carry occlusion alone; coloured ones carry a tint, whose peak is known.
    float chroma = (peak - min(color.r, min(color.g, color.b))) / max(peak, EPSILON);
    float reference = chroma > 0.2 ? TINT_PEAK : 1.0;
    float ao = clamp(peak / reference, 0.0, 1.0);
    tint = color / max(ao, 0.2);

    lightLevels = vec3(clamp(vec2(vaUV2) / 240.0, 0.0, 1.0), ao);
    emission = clamp(at_midBlock.w / 15.0, 0.0, 1.0);
    mask = materialMask(materialId(mc_Entity.x));
}
