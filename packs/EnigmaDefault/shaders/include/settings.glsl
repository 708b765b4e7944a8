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
#define SHADOW_PCF_SAMPLES 16 // Shadow filter taps, six tiers: 1 hard, or 2 to 16 in a rotated circle [1 2 4 8 12 16]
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
#define VOLUMETRIC_CLOUDS // Ray-marched clouds with self-shadowing (off: the vanilla cloud layer)
#define CLOUD_SAMPLES 32 // Cloud ray-march steps [16 32 48]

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

// --- water & post (H15) ----------------------------------------------------------------------

#define WATER_WAVES // Wind-driven waves on water (three drifting noise layers)
#define WATER_WAVE_STRENGTH 1.0 // Steepness of the waves [0.5 0.75 1.0 1.5 2.0]
#define WATER_REFLECTIONS // Water reflects the scene (off: the sky only)
#define WATER_SSR // Ray-marched screen-space reflections on water
#define SSR_STEPS 16 // Ray-march steps of the water reflections [8 12 16 24 32]
#define SSR_REFINE_STEPS 4 // Binary refinement steps after a reflection ray hits [0 2 4 6]
#define WATER_MIRROR_REFLECTION // Mirrored-image reflections where the ray march finds nothing
#define WATER_GLINTS // Sun and moon glints on water
#define WATER_FOAM // Foam along shorelines
#define REFRACTION // Water bends the view of what lies beneath it
#define REFRACTION_STRENGTH 1.0 // How far refraction bends the view [0.5 1.0 1.5 2.0]
#define UNDERWATER_FOG // Fog under water that swallows red light first
#define UNDERWATER_FOG_DENSITY 1.0 // Density of the underwater fog [0.5 1.0 1.5 2.0]
#define UNDERWATER_DISTORTION // Wavering view under water
#define UNDERWATER_DISTORTION_STRENGTH 1.0 // Strength of the underwater wavering [0.5 1.0 2.0]
#define VOLUMETRIC_LIGHT // Light shafts of the sun and moon, coloured through water
#define VL_SAMPLES 36 // Light-shaft samples per pixel [12 24 36 50]
#define VL_STRENGTH 1.0 // Brightness of the light shafts [0.5 1.0 1.5 2.0]
#define RAINBOW // A rainbow opposite a low sun while it rains
#define RAINBOW_STRENGTH 1.0 // Brightness of the rainbow [0.5 1.0 1.5]
#define BLOOM // Glow around bright light, from a 7-level tile atlas
#define BLOOM_STRENGTH 1.0 // Strength of the bloom [0.5 1.0 1.5 2.0]
#define BLOOM_DARK_BOOST 1.0 // Extra bloom at night and in caves [0.0 0.5 1.0 2.0]
#define TONEMAP // Lottes 2016 filmic tonemap (off: plain clipping)
#define TONEMAP_EXPOSURE 1.0 // Exposure before the tonemap [0.5 0.75 1.0 1.25 1.5 2.0]
#define TONEMAP_CONTRAST 1.35 // Tonemap contrast (Lottes' a) [1.0 1.2 1.35 1.5 1.7]
#define TONEMAP_SHOULDER 0.975 // Tonemap shoulder (Lottes' d) [0.95 0.97 0.975 0.98 0.99]
#define TONEMAP_HDR_MAX 12.0 // Scene brightness that becomes white [4.0 8.0 12.0 16.0 32.0]
#define TONEMAP_MID_IN 0.18 // Scene mid grey [0.18]
#define TONEMAP_MID_OUT 0.22 // Display brightness of scene mid grey [0.18 0.22 0.26]
#define TONEMAP_DARK_LIFT 0.3 // Lift of the darkest tones [0.0 0.15 0.3 0.5 0.75]
#define TONEMAP_WHITE_COMPRESSION 0.5 // How far highlights are pushed to white [0.0 0.25 0.5 0.75 1.0]
#define TONEMAP_DARK_DESATURATION 0.3 // Colour drained from the darkest tones [0.0 0.15 0.3 0.5]
#define COLOR_GRADING // Saturation and vibrance grading after the tonemap
#define T_SATURATION 1.0 // Saturation [0.8 0.9 1.0 1.1 1.2]
#define T_VIBRANCE 1.0 // Vibrance: extra saturation for muted colours [0.0 0.5 1.0 1.5 2.0]
