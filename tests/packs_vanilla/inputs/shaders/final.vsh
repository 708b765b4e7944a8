#version 120
// `at_velocity` is not part of the runtime's vertex record: it reads (0, 0, 0, 1).
attribute vec4 at_velocity;
varying vec2 texcoord;

void main() {
    gl_Position = ftransform();
    texcoord = gl_MultiTexCoord0.xy + at_velocity.xy;
}
