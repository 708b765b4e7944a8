#version 330 core
#line 1 0
#define ENIGMA 1
#define ENIGMA_STAGE_FRAGMENT 1
#define PPT_NONE 0
#define PPT_RAIN 1
#define PPT_SNOW 2
#line 2 1
// composite4 (fragment): the bloom tile atlas. colortex0's mip levels 2..8, generated just before
// this pass, each blurred 7x7 and stored encoded in its own tile of colortex4 (lib/bloom.glsl).

#define ENIGMA_USE_COLORTEX0
#line 1 2
// core.glsl: the engine library's main entry, turning one `#include` into every runtime uniform,
// the vertex inputs, opt-in samplers, the standard transform and small utilities.
//
// Usage: in any Enigma program, after its `#version` line, optionally define the samplers the
// program reads (`#define ENIGMA_USE_GTEXTURE`), then include `/include/core.glsl`.
// (The path is spelled out without the directive here: moderngl expands an include directive it
// finds anywhere in a source, comments included.)
//
// The compiler defines `ENIGMA` (= 1) and exactly one of `ENIGMA_STAGE_VERTEX`,
// `ENIGMA_STAGE_GEOMETRY`, `ENIGMA_STAGE_FRAGMENT`, `ENIGMA_STAGE_COMPUTE` before the first line.
//
// Uniforms are always declared: a uniform the program never reads is dropped by the GLSL compiler
// and costs nothing. Samplers are declared only on request (`ENIGMA_USE_<NAME>`, see below), so a
// program names the targets it reads: the build allocates render targets, and runs the shadow pass,
// only for what active programs sample. Names follow Iris; legacy aliases (`gcolor`, `gaux1`,
// `shadow`, `texture`, ...) are not declared, use the canonical names.
//
// Declare each name once: GLSL rejects a second `uniform float frameTimeCounter;` in the same
// program, so a program that includes this file must not redeclare what it declares.

#line 22 2
#define ENIGMA_CORE_GLSL

#line 1 3
// constants.glsl: math and world constants shared by the engine library.
//
// Has no dependencies, so any file may include it on its own; core.glsl includes it first.
// Values are `const float` rather than macros so they obey GLSL scoping and show up in compiler
// messages by name.

#line 8 3
#define ENIGMA_CONSTANTS_GLSL

const float PI = 3.14159265358979323846;
const float TAU = 6.28318530717958647692;
const float HALF_PI = 1.57079632679489661923;
const float INV_PI = 0.31830988618379067154;
const float INV_TAU = 0.15915494309189533577;
const float SQRT2 = 1.41421356237309504880;

// Smallest value used to keep divisions and normalisations finite.
const float EPSILON = 1e-6;

// Rec. 709 luma weights (linear RGB).
const vec3 ENIGMA_LUMA_WEIGHTS = vec3(0.2126, 0.7152, 0.0722);

// One in-game day, in ticks (`worldTime` runs 0..23999).
const int ENIGMA_TICKS_PER_DAY = 24000;

// Light levels reach the vertex stream as `vaUV2` in 1/16 steps: level L arrives as L * 16 (0..240).
const float ENIGMA_LIGHTMAP_SCALE = 1.0 / 256.0;
const float ENIGMA_LIGHTMAP_OFFSET = 8.0 / 256.0;

// `fogMode` reports the OpenGL fog enum, as Iris does.
const int ENIGMA_FOG_MODE_LINEAR = 9729;  // GL_LINEAR
const int ENIGMA_FOG_MODE_EXP = 2048;     // GL_EXP
const int ENIGMA_FOG_MODE_EXP2 = 2049;    // GL_EXP2

// `fogShape` values.
const int ENIGMA_FOG_SHAPE_SPHERE = 0;
const int ENIGMA_FOG_SHAPE_CYLINDER = 1;

// `isEyeInWater` values.
const int ENIGMA_EYE_IN_AIR = 0;
const int ENIGMA_EYE_IN_WATER = 1;
const int ENIGMA_EYE_IN_LAVA = 2;
const int ENIGMA_EYE_IN_POWDER_SNOW = 3;

#line 25 2

// ------------------------------------------------------------------------------------------------
// Matrices (view space is right-handed, camera at the origin looking down -Z)
// ------------------------------------------------------------------------------------------------

uniform mat4 gbufferModelView;             // player space -> view space, this frame
uniform mat4 gbufferModelViewInverse;
uniform mat4 gbufferPreviousModelView;     // same, previous frame
uniform mat4 gbufferProjection;            // view space -> clip space, this frame
uniform mat4 gbufferProjectionInverse;
uniform mat4 gbufferPreviousProjection;
uniform mat4 shadowModelView;              // player space -> shadow view space
uniform mat4 shadowModelViewInverse;
uniform mat4 shadowProjection;             // orthographic unless `shadowMapFov` is set
uniform mat4 shadowProjectionInverse;
uniform mat4 dhProjection;                 // Distant Horizons projection (never drawn by the engine)
uniform mat4 dhProjectionInverse;
uniform mat4 dhPreviousProjection;

// Per-draw matrices of the current pass. In the shadow pass they hold the shadow matrices, so the
// standard transform below is correct in every geometry pass.
uniform mat4 modelViewMatrix;              // model -> view
uniform mat4 modelViewMatrixInverse;
uniform mat4 projectionMatrix;             // view -> clip
uniform mat4 projectionMatrixInverse;
uniform mat4 textureMatrix;                // applied to `vaUV0`; identity unless animated
uniform mat3 normalMatrix;                 // model normal -> view normal
uniform vec3 chunkOffset;                  // added to `vaPosition` of chunk geometry
uniform float alphaTestRef;                // fragments with alpha <= this are discarded

// ------------------------------------------------------------------------------------------------
// Camera
// ------------------------------------------------------------------------------------------------

uniform float near;                        // near plane distance, in blocks
uniform float far;                         // render distance, in blocks
uniform vec3 cameraPosition;               // world position of the camera
uniform vec3 previousCameraPosition;
uniform ivec3 cameraPositionInt;           // floor(cameraPosition)
uniform vec3 cameraPositionFract;          // cameraPosition - cameraPositionInt
uniform ivec3 previousCameraPositionInt;
uniform vec3 previousCameraPositionFract;
uniform float eyeAltitude;                 // world Y of the eye
uniform vec3 eyePosition;                  // world position of the player's eye
uniform vec3 relativeEyePosition;
uniform vec3 playerLookVector;             // unit look direction, world space
uniform vec3 playerBodyVector;             // unit body direction, world space
uniform bool firstPersonCamera;

// ------------------------------------------------------------------------------------------------
// Viewport
// ------------------------------------------------------------------------------------------------

uniform float viewWidth;                   // in pixels
uniform float viewHeight;
uniform float aspectRatio;                 // viewWidth / viewHeight
uniform vec2 iris_ScreenSize;              // vec2(viewWidth, viewHeight)
uniform ivec2 atlasSize;                   // size of the bound block/item atlas, in texels
uniform ivec2 gtextureSize;                // size of the texture bound as `gtexture`

// ------------------------------------------------------------------------------------------------
// Time
// ------------------------------------------------------------------------------------------------

uniform int worldTime;                     // time of day in ticks, 0..23999 (0 = sunrise)
uniform int worldDay;                      // whole days elapsed
uniform int moonPhase;                     // 0..7
uniform int frameCounter;                  // frames rendered, wraps at 720720
uniform float frameTime;                   // seconds since the previous frame
uniform float frameTimeCounter;            // seconds since start, wraps at 3600
uniform float cloudTime;                   // cloud animation time
uniform ivec3 currentDate;                 // year, month (1..12), day (1..31)
uniform ivec3 currentTime;                 // hour, minute, second
uniform ivec2 currentYearTime;             // seconds elapsed in the year, seconds left

// ------------------------------------------------------------------------------------------------
// Celestial bodies (view space, length 100; rotated by `sunPathRotation`)
// ------------------------------------------------------------------------------------------------

uniform float sunAngle;                    // 0..1 over a day: 0 sunrise, 0.25 noon, 0.5 sunset
uniform float shadowAngle;                 // sunAngle by day, sunAngle - 0.5 by night
uniform vec3 sunPosition;
uniform vec3 moonPosition;
uniform vec3 shadowLightPosition;          // the sun by day, the moon by night
uniform vec3 upPosition;                   // world up

// ------------------------------------------------------------------------------------------------
// World, weather and biome
// ------------------------------------------------------------------------------------------------

uniform float rainStrength;                // 0..1
uniform float wetness;                     // rainStrength smoothed by wetness/dryness half-lives
uniform float thunderStrength;             // 0..1
uniform vec3 skyColor;                     // 0..1
uniform float ambientLight;                // dimension ambient light, 0..1
uniform float cloudHeight;                 // world Y of the cloud layer
uniform int bedrockLevel;                  // lowest world Y
uniform int heightLimit;                   // world height, in blocks
uniform int logicalHeightLimit;
uniform bool hasCeiling;
uniform bool hasSkylight;
uniform int biome;
uniform int biome_category;
uniform int biome_precipitation;           // PPT_NONE, PPT_RAIN or PPT_SNOW
uniform float rainfall;                    // biome downfall, 0..1
uniform float temperature;                 // biome temperature
uniform vec4 lightningBoltPosition;        // xyz relative to the camera, w = 1 while a bolt exists
uniform float dhNearPlane;                 // Distant Horizons (never drawn by the engine)
uniform float dhFarPlane;
uniform int dhRenderDistance;

// ------------------------------------------------------------------------------------------------
// Fog
// ------------------------------------------------------------------------------------------------

uniform vec3 fogColor;                     // 0..1; colortex0's default clear colour
uniform int fogMode;                       // ENIGMA_FOG_MODE_LINEAR / _EXP / _EXP2 (GL enums)
uniform int fogShape;                      // ENIGMA_FOG_SHAPE_SPHERE / _CYLINDER
uniform float fogDensity;
uniform float fogStart;                    // in blocks
uniform float fogEnd;

// ------------------------------------------------------------------------------------------------
// Eye and player state
// ------------------------------------------------------------------------------------------------

uniform int isEyeInWater;                  // ENIGMA_EYE_IN_AIR / _WATER / _LAVA / _POWDER_SNOW
uniform ivec2 eyeBrightness;               // block, sky light at the eye, 0..240
uniform ivec2 eyeBrightnessSmooth;         // same, smoothed by `eyeBrightnessHalflife`
uniform float centerDepthSmooth;           // depth at the screen centre, smoothed
uniform float blindness;                   // 0..1
uniform float darknessFactor;              // 0..1
uniform float darknessLightFactor;
uniform float nightVision;                 // 0..1
uniform float screenBrightness;            // the gamma slider, 0..1
uniform float playerMood;
uniform float constantMood;
uniform bool hideGUI;
uniform bool isRightHanded;
uniform bool is_sneaking;
uniform bool is_sprinting;
uniform bool is_hurt;
uniform bool is_invisible;
uniform bool is_burning;
uniform bool is_on_ground;
uniform bool isSpectator;
uniform float currentPlayerHealth;
uniform float maxPlayerHealth;
uniform float currentPlayerHunger;
uniform float maxPlayerHunger;
uniform float currentPlayerArmor;
uniform float maxPlayerArmor;
uniform float currentPlayerAir;
uniform float maxPlayerAir;
uniform float pi;                          // Iris exposes PI as a uniform too

// ------------------------------------------------------------------------------------------------
// Rendering state and ID maps
// ------------------------------------------------------------------------------------------------

uniform int renderStage;                   // MC_RENDER_STAGE_* of the current draw
uniform ivec4 blendFunc;                   // src RGB, dst RGB, src alpha, dst alpha (GL enums)
uniform vec4 entityColor;                  // rgb = hurt/flash tint, a = its strength
uniform int entityId;                      // from entity.properties, -1 when unmapped
uniform int blockEntityId;                 // from block.properties, -1 when unmapped
uniform int currentRenderedItemId;         // from item.properties, -1 when unmapped
uniform int heldItemId;                    // main hand, from item.properties
uniform int heldItemId2;                   // off hand
uniform int heldBlockLightValue;           // light emitted by the held block, 0..15
uniform int heldBlockLightValue2;
uniform vec3 heldBlockLightColor;
uniform vec3 heldBlockLightColor2;
uniform int currentSelectedBlockId;
uniform vec3 currentSelectedBlockPos;      // relative to the camera
uniform int currentColorSpace;

// ------------------------------------------------------------------------------------------------
// Vertex inputs (vertex stage only). Locations are fixed so every program shares one vertex layout;
// define ENIGMA_NO_VERTEX_INPUTS to declare your own instead.
// ------------------------------------------------------------------------------------------------

#line 218 2

// ------------------------------------------------------------------------------------------------
// Samplers (opt-in). Define ENIGMA_USE_<NAME> before including, e.g. ENIGMA_USE_COLORTEX3.
// With ENIGMA_SHADOW_HARDWARE_FILTERING the shadow depth textures become comparison samplers
// (pair it with `const bool shadowHardwareFiltering = true;`).
// ------------------------------------------------------------------------------------------------

#line 240 2

#line 242 2
uniform sampler2D colortex0;
#line 289 2

#line 299 2

// Spelled out twice rather than through a type macro, so the declaration reads as a sampler even to a
// scan that does not expand macros.
#line 316 2

#line 341 2

// ------------------------------------------------------------------------------------------------
// Small utilities (every stage)
// ------------------------------------------------------------------------------------------------

// Normalise without producing NaN for a zero vector (an unset uniform reads as zero).
vec3 enigmaSafeNormalize(vec3 v) {
    return v / max(length(v), EPSILON);
}

float enigmaLuma(vec3 rgb) {
    return dot(rgb, ENIGMA_LUMA_WEIGHTS);
}

// Window-space depth (0..1, the value stored in depthtexN) -> positive distance along the view axis,
// for the perspective projection built from `near` and `far`.
float enigmaLinearizeDepth(float depth) {
    float ndc = depth * 2.0 - 1.0;
    return 2.0 * near * far / max(far + near - ndc * (far - near), EPSILON);
}

// Inverse of enigmaLinearizeDepth: view distance -> window-space depth.
float enigmaDelinearizeDepth(float viewDistance) {
    float ndc = (far + near - 2.0 * near * far / max(viewDistance, EPSILON)) / max(far - near, EPSILON);
    return ndc * 0.5 + 0.5;
}

vec3 enigmaProjectAndDivide(mat4 projection, vec3 position) {
    vec4 clip = projection * vec4(position, 1.0);
    return clip.xyz / clip.w;
}

// Screen position (xy = 0..1 texture coordinate, z = window depth 0..1) -> view position.
vec3 enigmaScreenToView(vec3 screenPos) {
    return enigmaProjectAndDivide(gbufferProjectionInverse, screenPos * 2.0 - 1.0);
}

// View position -> screen position (xy = 0..1 texture coordinate, z = window depth 0..1).
vec3 enigmaViewToScreen(vec3 viewPos) {
    return enigmaProjectAndDivide(gbufferProjection, viewPos) * 0.5 + 0.5;
}

// View position -> player space (world axes, origin at the camera).
vec3 enigmaViewToPlayer(vec3 viewPos) {
    return mat3(gbufferModelViewInverse) * viewPos + gbufferModelViewInverse[3].xyz;
}

// Player space -> view position.
vec3 enigmaPlayerToView(vec3 playerPos) {
    return mat3(gbufferModelView) * playerPos + gbufferModelView[3].xyz;
}

// Player space -> absolute world position.
vec3 enigmaPlayerToWorld(vec3 playerPos) {
    return playerPos + cameraPosition;
}

// Vanilla's fixed per-face brightness (top 1.0, north/south 0.8, east/west 0.6, bottom 0.5) for a
// world-aligned normal, blended for slanted ones. A missing (zero) normal gives 1.0.
float enigmaFaceShade(vec3 normal) {
    vec3 a = abs(normal);
    float total = a.x + a.y + a.z;
    if (total < EPSILON) {
        return 1.0;
    }
    float up = normal.y > 0.0 ? 1.0 : 0.5;
    return (a.x * 0.6 + a.y * up + a.z * 0.8) / total;
}

// ------------------------------------------------------------------------------------------------
// Standard vertex transform (vertex stage only)
// ------------------------------------------------------------------------------------------------

#line 451 2

// ------------------------------------------------------------------------------------------------
// Fragment helpers
// ------------------------------------------------------------------------------------------------

#line 457 2

// 0..1 texture coordinate of the current fragment on a screen-sized target.
vec2 enigmaScreenUV() {
    return gl_FragCoord.xy / max(vec2(viewWidth, viewHeight), vec2(1.0));
}

#line 464 2

#line 1 4
// bloom.glsl: colortex0's mip levels -> a 7-tile bloom atlas (composite4), and the atlas -> a bloom
// colour per pixel (composite5).
//
// Tile t (0..6) holds mip level t + 2 of colortex0 (1/4 down to 1/256 of the screen), blurred with a
// 7x7 binomial kernel (row 6 of Pascal's triangle, 1 6 15 20 15 6 1, over 64 per axis). Because a
// texel of level L already averages 2^L x 2^L screen pixels, the same 7-texel kernel blurs ever wider
// at each level, and the average of the seven tiles is a wide, smooth glow.
//
// Layout: tile 0 at the bottom-left corner, tiles 1..6 in a row to its right, each exactly the size
// of its mip level, so one atlas texel is one mip texel (no resampling), with BLOOM_PAD empty pixels
// around every tile so bilinear reads never bleed between tiles.
//
// Values are stored as pow(x / 128, 0.25): the fourth root spends the target's precision on the dim
// range where bloom is visible, and everything up to 128 fits in 0..1.

#line 1 5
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
#line 18 4

const int BLOOM_TILES = 7;
const int BLOOM_FIRST_LOD = 2;
const float BLOOM_PAD = 2.0;
const float BLOOM_RANGE = 128.0;

float bloomEncode(float x) {
    return pow(clamp(x / BLOOM_RANGE, 0.0, 1.0), 0.25);
}

vec3 bloomEncode(vec3 x) {
    return pow(clamp(x / BLOOM_RANGE, 0.0, 1.0), vec3(0.25));
}

float bloomDecode(float e) {
    float e2 = e * e;
    return e2 * e2 * BLOOM_RANGE;
}

vec3 bloomDecode(vec3 e) {
    vec3 e2 = e * e;
    return e2 * e2 * BLOOM_RANGE;
}

// Size in texels of mip level `lod` of a `screen`-sized texture: GL halves and rounds down, never
// below one texel.
vec2 bloomMipSize(vec2 screen, int lod) {
    return max(floor(screen / exp2(float(lod))), vec2(1.0));
}

// Tile `tile` of the atlas as a pixel rectangle: xy = lower-left corner, zw = size.
vec4 bloomTileRect(int tile, vec2 screen) {
    vec2 size = bloomMipSize(screen, tile + BLOOM_FIRST_LOD);
    float x = BLOOM_PAD;
    for (int i = 0; i < tile; i++) {
        x += bloomMipSize(screen, i + BLOOM_FIRST_LOD).x + 2.0 * BLOOM_PAD;
    }
    return vec4(x, BLOOM_PAD, size);
}

// Binomial weight of tap `i` in -3..3: 1 6 15 20 15 6 1, over 64.
float bloomBinomial(int i) {
    int a = abs(i);
    return (a == 0 ? 20.0 : a == 1 ? 15.0 : a == 2 ? 6.0 : 1.0) / 64.0;
}

// The 7x7 binomial blur of level `lod` of `source` around texel `texel` (edges clamp).
vec3 bloomBlurLevel(sampler2D source, ivec2 texel, int lod, ivec2 size) {
    vec3 sum = vec3(0.0);
    for (int y = -3; y <= 3; y++) {
        float wy = bloomBinomial(y);
        for (int x = -3; x <= 3; x++) {
            ivec2 p = clamp(texel + ivec2(x, y), ivec2(0), size - 1);
            // Clamp before summing: one non-finite texel must not spread over the whole tile.
            vec3 c = clamp(texelFetch(source, p, lod).rgb, 0.0, BLOOM_RANGE);
            sum += c * (wy * bloomBinomial(x));
        }
    }
    return sum;
}

// composite4's work for one atlas pixel (`pixel` = gl_FragCoord.xy): the encoded blurred colour of
// the tile under it, alpha 1; (0, 0, 0, 0) in the padding.
vec4 bloomAtlasPixel(sampler2D source, vec2 pixel, vec2 screen) {
    for (int t = 0; t < BLOOM_TILES; t++) {
        vec4 rect = bloomTileRect(t, screen);
        vec2 local = pixel - rect.xy;
        if (all(greaterThanEqual(local, vec2(0.0))) && all(lessThan(local, rect.zw))) {
            int lod = t + BLOOM_FIRST_LOD;
            vec3 blurred = bloomBlurLevel(source, ivec2(local), lod, ivec2(rect.zw));
            return vec4(bloomEncode(blurred), 1.0);
        }
    }
    return vec4(0.0);
}

// Decoded tile `tile` at screen coordinate `uv` (0..1), bilinear inside the tile only.
vec3 bloomReadTile(sampler2D atlas, int tile, vec2 uv, vec2 screen) {
    vec4 rect = bloomTileRect(tile, screen);
    vec2 inside = clamp(uv * rect.zw, vec2(0.5), rect.zw - 0.5);
    return bloomDecode(texture(atlas, (rect.xy + inside) / screen).rgb);
}

// The bloom colour at `uv`: the seven tiles averaged with equal weight.
vec3 bloomGather(sampler2D atlas, vec2 uv, vec2 screen) {
    vec3 sum = vec3(0.0);
    for (int t = 0; t < BLOOM_TILES; t++) {
        sum += bloomReadTile(atlas, t, uv, screen);
    }
    return sum / float(BLOOM_TILES);
}

// How much bloom to mix in: BLOOM_STRENGTH, raised in the dark (`darkness` 0..1) by BLOOM_DARK_BOOST,
// so lights glow more at night and in caves than at noon.
float bloomAmount(float darkness) {
    return clamp(0.08 * BLOOM_STRENGTH * (1.0 + BLOOM_DARK_BOOST * clamp(darkness, 0.0, 1.0)), 0.0, 1.0);
}
#line 8 1

const bool colortex0MipmapEnabled = true;

in vec2 texcoord;

/* RENDERTARGETS: 4 */
layout(location = 0) out vec4 outAtlas;

void main() {
    outAtlas = bloomAtlasPixel(colortex0, gl_FragCoord.xy, vec2(viewWidth, viewHeight));
}
