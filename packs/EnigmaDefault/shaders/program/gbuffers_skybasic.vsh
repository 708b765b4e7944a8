#version 330 core
// gbuffers_skybasic (vertex): the sky dome around the camera. Colour is computed per fragment
// from the view direction, so the dome's tessellation never shows.

#include "/include/core.glsl"

void main() {
    gl_Position = enigmaClipPosition();
}
