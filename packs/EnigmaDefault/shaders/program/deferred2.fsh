#version 330 core
// deferred2 (fragment): a copy of the lit opaque scene for gbuffers_water's reflections.
//
// gbuffers_water blends into colortex0, so it must not also sample colortex0: a texture that is
// read and written in the same draw is a GL feedback loop with undefined results. This pass copies
// deferred1's output into colortex6 once, and water reads the copy.

#define ENIGMA_USE_COLORTEX0
#include "/include/core.glsl"

/*
const int colortex6Format = RGBA16F;
*/

in vec2 texcoord;

/* RENDERTARGETS: 6 */
layout(location = 0) out vec4 outScene;

void main() {
    outScene = vec4(texelFetch(colortex0, ivec2(gl_FragCoord.xy), 0).rgb, 1.0);
}
