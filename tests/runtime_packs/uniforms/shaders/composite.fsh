#version 330 core
uniform float sunAngle;
uniform int worldTime;
uniform float rainStrength;
uniform float cloudHeight;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(sunAngle, float(worldTime) / 24000.0, rainStrength, cloudHeight / 256.0);
}
