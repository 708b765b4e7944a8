#version 120
// Everything but the sky falls back to this program and draws nothing, so the sky stays in view.

void main() {
    gl_Position = ftransform();
}
