#version 330 core
// Passes the block ID through unchanged; the fragment colours by it.
in vec3 vaPosition;
in vec2 vaUV0;
in vec4 mc_Entity;
uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform vec3 chunkOffset;
out vec2 texCoord;
flat out int blockId;
void main() {
    vec3 viewPos = (modelViewMatrix * vec4(vaPosition + chunkOffset, 1.0)).xyz;
    gl_Position = projectionMatrix * vec4(viewPos, 1.0);
    texCoord = vaUV0;
    blockId = int(mc_Entity.x + 0.5 * sign(mc_Entity.x));
}
