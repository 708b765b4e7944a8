#version 330 core
// The standard transform, spelled out as the engine's gbuffers_water does it.
in vec3 vaPosition;
uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform vec3 chunkOffset;
void main() {
    vec3 viewPos = (modelViewMatrix * vec4(vaPosition + chunkOffset, 1.0)).xyz;
    gl_Position = projectionMatrix * vec4(viewPos, 1.0);
}
