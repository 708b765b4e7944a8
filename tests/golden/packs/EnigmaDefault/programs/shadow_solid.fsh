#version 330 core
#line 2 1
// shadow_solid (fragment): opaque casters. They block the light outright, so the light colour
// behind them never matters (readers take shadowcolor0 only where shadowtex1 says the light got
// past every opaque caster); they write the clear value, white, and nothing else: no texture
// fetch, no alpha test, no discard, which lets the rasteriser test depth early. The full program
// (shadow.fsh) handles the cutout and translucent casters.

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outTint;

void main() {
    outTint = vec4(1.0);
}
