#version 330 core
in vec3 vaPosition;
in vec4 vaColor;
uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
out vec4 tint;
void main() {
    tint = vaColor;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(vaPosition, 1.0);
}
