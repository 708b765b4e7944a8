#version 330 core
#line 2 1
// The engine's fullscreen vertex shader: used for any fullscreen program (deferred, composite, final,
// …) that ships a .fsh without a .vsh. The runtime draws one triangle covering the viewport whose
// positions are in [0, 1] (vaPosition) with matching texture coordinates (vaUV0).
in vec3 vaPosition;
in vec2 vaUV0;
out vec2 texcoord;
void main() {
    texcoord = vaUV0;
    gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0);
}
