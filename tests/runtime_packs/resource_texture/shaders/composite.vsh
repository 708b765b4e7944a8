#version 330 core
in vec3 vaPosition;
in vec2 vaUV0;
out vec2 texcoord;
void main() {
    texcoord = vaUV0;
    gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0);
}
