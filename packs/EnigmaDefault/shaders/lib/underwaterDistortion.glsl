// underwaterDistortion.glsl: a screen coordinate and the time -> the wavering coordinate to read
// the final image at while the eye is under water.

#include "/include/settings.glsl"

// A diagonal sine ripple (two slightly detuned waves, so it never looks like a clean grid) whose
// amplitude fades to nothing at the screen border, where clamped edge texels would smear.
vec2 underwaterDistort(vec2 uv, float t) {
    t = mod(t, 600.0);
    float phase = (uv.x + uv.y) * 26.0 + t * 2.4;
    vec2 wave = vec2(sin(phase), cos(phase * 0.87 + uv.x * 9.0 + 1.3));
    vec2 border = min(uv, 1.0 - uv);
    float fade = smoothstep(0.0, 0.04, min(border.x, border.y));
    return uv + wave * (0.0022 * UNDERWATER_DISTORTION_STRENGTH * fade);
}
