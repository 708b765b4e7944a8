#version 330 core
// Every translucent terrain fragment that survives the depth test marks colortex3 (cleared to 0).
/* RENDERTARGETS: 3 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(1.0);
}
