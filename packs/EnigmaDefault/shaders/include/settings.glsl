// settings.glsl: every user-facing option of EnigmaDefault, turning the option screen and the
// quality profiles (shaders.properties) into preprocessor switches and constants.
//
// Each effect has an annotated option: a `#define NAME // comment` toggle (turn it off by
// commenting the line, or with `!NAME` in a profile) or a value with its allowed list in brackets.
// The profiles POTATO ... ULTRA in shaders.properties set these names; nothing else reads the
// option screen. Values here are the HIGH defaults.
//
// No include guard: bundle.json's `include_mode: once` splices each file once per program, and a
// guard macro written `#define X` would itself be discovered as a boolean option.

// --- shadows ---------------------------------------------------------------------------------

#define SHADOWS // Sun and moon shadows from the distorted shadow map
const int shadowMapResolution = 2048; // Shadow map size in texels [512 1024 2048]
const float shadowDistance = 128.0; // Blocks the shadow map reaches around the camera [64.0 96.0 128.0 160.0]
// Tilts the sun's path off the east-west line so noon shadows fall sideways, not straight down.
const float sunPathRotation = -30.0; // Sun path tilt in degrees [-40.0 -30.0 -20.0 0.0 20.0 30.0]
#define SHADOW_DISTORTION 0.85 // How strongly shadow texels crowd near the camera (0 = even) [0.0 0.7 0.8 0.85 0.9]
#define SHADOW_PCF_SAMPLES 16 // Shadow filter taps: 1 hard, 4, 8, or 16 in a rotated circle [1 4 8 16]
#define SHADOW_SOFTNESS 1.0 // Shadow filter radius, in texels at the camera [0.5 1.0 1.5 2.0]
#define SHADOW_FADE_BLOCKS 16.0 // Blocks over which shadows fade out before the shadow distance [8.0 16.0 32.0]
#define SHADOW_COLOR // Translucent casters (water, glass, ice) tint the light passing through them
#define WATER_CAUSTICS // Caustic pattern in sunlight under water

// --- sky -------------------------------------------------------------------------------------

#define SKY_GLARE // Glare around the sun and moon
#define SUN_GLARE_STRENGTH 1.0 // Brightness of the sun and moon glare [0.0 0.5 1.0 1.5 2.0]
#define SUN_GLARE_VISFACTOR 0.5 // Share of the glare that stays visible in rain (0 = gone, 1 = all) [0.0 0.25 0.5 0.75 1.0]
#define SUNSET_WARMTH 1.0 // Strength of the warm sky around a low sun [0.0 0.5 1.0 1.5]
#define STARS // Stars in the night sky

// --- lighting --------------------------------------------------------------------------------

#define DIFFUSE_MODEL 1 // Sunlight falloff: 0 = wrapped Lambert, 1 = half Lambert [0 1]
#define SPECULAR // Sun and moon highlights on terrain
#define SPECULAR_MODEL 1 // Highlight model: 0 = Blinn-Phong, 1 = GGX [0 1]
#define BLOCK_LIGHT_STRENGTH 1.0 // Brightness of torches and glowing blocks [0.5 1.0 1.5 2.0]
#define AMBIENT_STRENGTH 1.0 // Brightness of the sky's ambient light [0.5 1.0 1.5]
#define DISTANCE_FOG // Far terrain fades into the sky colour

// --- ambient occlusion -----------------------------------------------------------------------

#define SSAO // Screen-space ambient occlusion (from depth only)
#define SSAO_SAMPLES 12 // Occlusion sample pairs: 4 fast, 12 quality [4 8 12]
#define SSAO_RADIUS 0.6 // Occlusion reach in blocks [0.3 0.6 1.0]
#define SSAO_INTENSITY 1.5 // Occlusion strength, applied as a power [1.0 1.5 2.0 3.0]
