#version 330 core
// Samples colortex5 so the build allocates it; the picture itself does not matter.
uniform sampler2D colortex5;
in vec2 texcoord;
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(fract(texture(colortex5, texcoord).rgb), 1.0);
}
