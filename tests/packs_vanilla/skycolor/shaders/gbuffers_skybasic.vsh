#version 120
// The sky dome with the colour vanilla feeds it.
varying vec4 color;

void main() {
    gl_Position = ftransform();
    color = gl_Color;
}
