#version 330 core
// A gradient at screen size (colortex2), read through a function parameter by composite2.
in vec2 texcoord;
/* RENDERTARGETS: 2 */
layout(location = 0) out vec4 ramp;
void main() {
    ramp = vec4(texcoord, 0.25, 1.0);
}
