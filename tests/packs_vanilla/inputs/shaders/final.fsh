#version 120
// Reads inputs the preview models (colortex0, rainStrength, viewWidth) and some it does not: a
// sampler only a dummy texture feeds (Distant Horizons' depth: there is no DH terrain), two fixed
// placeholders and a uniform nothing sets. The unmodelled ones add nothing to the picture.
uniform sampler2D colortex0;
uniform sampler2D dhDepthTex0;
uniform float rainStrength;
uniform float viewWidth;
uniform float thunderStrength;
uniform int heldItemId;
uniform float inputsTestUnset;
varying vec2 texcoord;

void main() {
    vec4 unmodelled = texture2D(dhDepthTex0, texcoord) * (thunderStrength + float(heldItemId) + inputsTestUnset);
    gl_FragColor = texture2D(colortex0, texcoord) * (1.0 - rainStrength) + unmodelled;
    gl_FragColor.a = min(1.0, viewWidth);
}
