#version 330 core
// Translucent blocks still cast shadows (the shadow pass draws them) but are not drawn here, so
// the camera sees the terrain behind them and depthtex0 holds its depth.
/* RENDERTARGETS: 3 */
layout(location = 0) out vec4 out0;
void main() {
    discard;
}
