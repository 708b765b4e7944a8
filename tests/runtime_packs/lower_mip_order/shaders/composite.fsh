#version 330 core
// A vertical gradient into colortex1, read by every later pass with an implicit level of detail.
in vec2 texcoord;
/* RENDERTARGETS: 1 */
layout(location = 0) out vec4 ramp;
void main() {
    ramp = vec4(texcoord.y, 0.5, 0.0, 1.0);
}
