#version 330 core
// final (fragment): copies colortex0 to the screen unchanged.

#define ENIGMA_USE_COLORTEX0
#include "/include/core.glsl"

in vec2 texCoord;

layout(location = 0) out vec4 outColor0;

void main() {
    outColor0 = vec4(texture(colortex0, texCoord).rgb, 1.0);
}
