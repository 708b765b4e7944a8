#version 330 core
// Opaque terrain with its position in the shadow map's clip space. The position is pushed a
// twentieth of a block along the face normal first (normal-offset bias), so a face lit by the sun
// does not shadow itself through the map's finite resolution.
in vec3 vaPosition;
in vec3 vaNormal;
uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform mat4 shadowModelView;
uniform mat4 shadowProjection;
uniform vec3 chunkOffset;
out vec4 shadowClip;
out vec3 worldNormal;
void main() {
    vec3 player = vaPosition + chunkOffset;
    gl_Position = projectionMatrix * (modelViewMatrix * vec4(player, 1.0));
    worldNormal = vaNormal;
    shadowClip = shadowProjection * (shadowModelView * vec4(player + vaNormal * 0.05, 1.0));
}
