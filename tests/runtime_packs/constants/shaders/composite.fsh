#version 330 core
// Writes one exactly representable colour (51, 102, 204) / 255 over the whole screen.
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(0.2, 0.4, 0.8, 1.0);
}
