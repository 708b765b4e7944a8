// tonemap.glsl: HDR scene colour -> display sRGB, through the Lottes 2016 curve and colour grading.
//
// Stages, in order (each a function so tests can check them alone):
//   1. exposure (TONEMAP_EXPOSURE);
//   2. the curve of Lottes, "Advanced Techniques and Optimization of HDR Color Pipelines" (GDC 2016):
//      f(x) = x^a / (x^(a*d) * b + c), with a = contrast, d = shoulder, and b, c solved so that
//      f(midIn) = midOut and f(hdrMax) = 1;
//   3. linear -> sRGB transfer function (IEC 61966-2-1);
//   4. dark lift: below a small luma, blend towards a softer gamma so shadows stay readable;
//   5. white compression: the brightest channels pull the colour towards white, like film;
//   6. dark desaturation: colours lose saturation as they approach black;
//   7. grading: saturation and vibrance (muted colours gain more than vivid ones).

#include "/include/settings.glsl"

// Largest finite half float: colortex0 is RGBA16F, so nothing real lies above it, and clamping there
// keeps x^a finite in 32-bit floats (65504^2 is still far below 3.4e38).
const float TONEMAP_INPUT_MAX = 65504.0;

// The curve's constants are solved here, once, at compile time; a and d are the options themselves.
const float LOTTES_A = TONEMAP_CONTRAST;
const float LOTTES_D = TONEMAP_SHOULDER;
const float LOTTES_MID_IN_A = pow(TONEMAP_MID_IN, LOTTES_A);
const float LOTTES_MID_IN_AD = pow(TONEMAP_MID_IN, LOTTES_A * LOTTES_D);
const float LOTTES_HDR_MAX_A = pow(TONEMAP_HDR_MAX, LOTTES_A);
const float LOTTES_HDR_MAX_AD = pow(TONEMAP_HDR_MAX, LOTTES_A * LOTTES_D);
const float LOTTES_DENOM = (LOTTES_HDR_MAX_AD - LOTTES_MID_IN_AD) * TONEMAP_MID_OUT;
const float LOTTES_B = (LOTTES_HDR_MAX_A * TONEMAP_MID_OUT - LOTTES_MID_IN_A) / LOTTES_DENOM;
const float LOTTES_C = (LOTTES_HDR_MAX_AD * LOTTES_MID_IN_A - LOTTES_HDR_MAX_A * LOTTES_MID_IN_AD * TONEMAP_MID_OUT)
    / LOTTES_DENOM;

// Luma weights of linear Rec. 709 primaries; the grading stages use them on sRGB-encoded values
// too, where they only need to rank brightness, not measure it.
const vec3 TONEMAP_LUMA = vec3(0.2126, 0.7152, 0.0722);

// Stage 2 for one channel: 0 maps to 0 and the curve rises monotonically (b, c > 0 and d <= 1 for
// every allowed option value), reaching 1 at TONEMAP_HDR_MAX; the result is clamped to 1 above it.
float lottesCurve(float x) {
    // min() also turns +inf into the largest half float; max() keeps pow() away from negatives.
    x = clamp(x, 0.0, TONEMAP_INPUT_MAX);
    float xa = pow(x, LOTTES_A);
    float xad = pow(x, LOTTES_A * LOTTES_D);
    return min(xa / (xad * LOTTES_B + LOTTES_C), 1.0);
}

vec3 lottesCurve(vec3 x) {
    return vec3(lottesCurve(x.r), lottesCurve(x.g), lottesCurve(x.b));
}

// Stage 3: the sRGB encoding of IEC 61966-2-1 (linear segment below 0.0031308).
float srgbEncode(float linear) {
    linear = clamp(linear, 0.0, 1.0);
    return linear <= 0.0031308 ? linear * 12.92 : 1.055 * pow(linear, 1.0 / 2.4) - 0.055;
}

vec3 srgbEncode(vec3 linear) {
    return vec3(srgbEncode(linear.r), srgbEncode(linear.g), srgbEncode(linear.b));
}

// Stage 4: near black, mix in a gentler gamma (pow(x, 1 / (1 + lift))). The weight fades out by a
// luma of 0.25, so midtones and highlights are untouched; 0 stays 0.
vec3 tonemapDarkLift(vec3 color) {
    float luma = dot(color, TONEMAP_LUMA);
    float weight = (1.0 - smoothstep(0.0, 0.25, luma)) * TONEMAP_DARK_LIFT;
    vec3 lifted = pow(max(color, vec3(0.0)), vec3(1.0 / (1.0 + TONEMAP_DARK_LIFT)));
    return mix(color, lifted, weight);
}

// Stage 5: as the brightest channel nears 1, pull the colour towards white, so a saturated highlight
// ends in white rather than a flat coloured patch.
vec3 tonemapWhiteCompression(vec3 color) {
    float peak = max(color.r, max(color.g, color.b));
    float weight = smoothstep(0.8, 1.0, peak);
    return mix(color, vec3(peak), weight * weight * TONEMAP_WHITE_COMPRESSION);
}

// Stage 6: shadows drift towards grey, which keeps very dark tones from looking oversaturated.
vec3 tonemapDarkDesaturation(vec3 color) {
    float luma = dot(color, TONEMAP_LUMA);
    float weight = (1.0 - smoothstep(0.0, 0.2, luma)) * TONEMAP_DARK_DESATURATION;
    return mix(color, vec3(luma), weight);
}

// Stage 7: saturation around luma, with vibrance adding up to 7 % more for muted colours (spread
// between brightest and darkest channel small against the brightest) than for vivid ones.
vec3 colorGrade(vec3 color) {
    float peak = max(color.r, max(color.g, color.b));
    float low = min(color.r, min(color.g, color.b));
    float spread = (peak - low) / max(peak, 1e-5);
    float amount = T_SATURATION * (1.0 + 0.07 * T_VIBRANCE * (1.0 - spread));
    float luma = dot(color, TONEMAP_LUMA);
    return clamp(vec3(luma) + (color - vec3(luma)) * amount, 0.0, 1.0);
}

// The whole chain: linear HDR in, display-ready sRGB in 0..1 out.
vec3 tonemap(vec3 hdr) {
    // Multiply after clamping, so an infinite input cannot turn into inf * 0 = NaN for exposure 0.
    vec3 color = clamp(hdr, 0.0, TONEMAP_INPUT_MAX) * TONEMAP_EXPOSURE;
#ifdef TONEMAP
    color = lottesCurve(color);
#else
    color = clamp(color, 0.0, 1.0);
#endif
    color = srgbEncode(color);
#ifdef TONEMAP
    color = tonemapDarkLift(color);
    color = tonemapWhiteCompression(color);
    color = tonemapDarkDesaturation(color);
#endif
#ifdef COLOR_GRADING
    color = colorGrade(color);
#endif
    return clamp(color, 0.0, 1.0);
}
