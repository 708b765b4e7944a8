#version 330 core
// composite4 (fragment): the bloom tile atlas. colortex0's mip levels 2..8, generated just before
// this pass, each blurred 7x7 and stored encoded in its own tile of colortex4 (lib/bloom.glsl).

#define ENIGMA_USE_COLORTEX0
#include "/include/core.glsl"
#include "/lib/bloom.glsl"

const bool colortex0MipmapEnabled = true;

in vec2 texcoord;

/* RENDERTARGETS: 4 */
layout(location = 0) out vec4 outAtlas;

void main() {
    outAtlas = bloomAtlasPixel(colortex0, gl_FragCoord.xy, vec2(viewWidth, viewHeight));
}
