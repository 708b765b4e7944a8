#version 330 core
// final (fragment): the graded image to the screen, wavering while the eye is under water.

#define ENIGMA_USE_COLORTEX0
#include "/include/core.glsl"
#include "/include/settings.glsl"
#include "/lib/underwaterDistortion.glsl"

in vec2 texcoord;

layout(location = 0) out vec4 outColor;

void main() {
    vec2 uv = texcoord;
#ifdef UNDERWATER_DISTORTION
    if (isEyeInWater == ENIGMA_EYE_IN_WATER) {
        uv = underwaterDistort(uv, frameTimeCounter);
    }
#endif
    outColor = vec4(texture(colortex0, uv).rgb, 1.0);
}
