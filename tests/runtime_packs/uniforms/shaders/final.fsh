#version 330 core
uniform sampler2D colortex0;
uniform float viewWidth;
uniform float viewHeight;
uniform int frameCounter;
uniform float halfWidth;
in vec2 texcoord;
layout(location = 0) out vec4 out0;
void main() {
    // colortex0 is sampled so the composite's target stays allocated; its value does not matter.
    vec4 unused = texture(colortex0, texcoord) * 0.0;
    out0 = vec4(viewWidth / 255.0, viewHeight / 255.0, float(frameCounter) / 255.0, halfWidth / 255.0) + unused;
}
