#version 330 core
// gbuffers_skybasic (fragment): a gradient from `fogColor` at the horizon to `skyColor` overhead.
// Stars keep their vertex colour.

#include "/include/core.glsl"
#include "/include/sky.glsl"

in vec4 tint;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor0;

void main() {
#ifdef MC_RENDER_STAGE_STARS
    if (renderStage == MC_RENDER_STAGE_STARS) {
        outColor0 = tint;
        return;
    }
#endif
    outColor0 = vec4(enigmaSkyColorAtFragment(), 1.0);
}
