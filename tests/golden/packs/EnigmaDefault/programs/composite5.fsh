#version 330 core
#line 1 0
#define ENIGMA 1
#define ENIGMA_STAGE_FRAGMENT 1
#define PPT_NONE 0
#define PPT_RAIN 1
#define PPT_SNOW 2
#line 2 1
// composite5 (fragment): bloom from the tile atlas mixed into the HDR scene, then the Lottes
// tonemap and colour grading, leaving display-ready sRGB in colortex0.

// Settings first: whether colortex4 is sampled at all depends on BLOOM.
#line 1 2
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
#line 7 1
#define ENIGMA_USE_COLORTEX0
#line 9 1
#define ENIGMA_USE_COLORTEX4
#line 1 3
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

#line 22 3
#define ENIGMA_CORE_GLSL

#line 1 4
// constants.glsl: math and world constants shared by the engine library.
//
// Has no dependencies, so any file may include it on its own; core.glsl includes it first.
// Values are `const float` rather than macros so they obey GLSL scoping and show up in compiler
// messages by name.

#line 8 4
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

#line 25 3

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

#line 218 3

// ------------------------------------------------------------------------------------------------
// Samplers (opt-in). Define ENIGMA_USE_<NAME> before including, e.g. ENIGMA_USE_COLORTEX3.
// With ENIGMA_SHADOW_HARDWARE_FILTERING the shadow depth textures become comparison samplers
// (pair it with `const bool shadowHardwareFiltering = true;`).
// ------------------------------------------------------------------------------------------------

#line 240 3

#line 242 3
uniform sampler2D colortex0;
#line 254 3
uniform sampler2D colortex4;
#line 289 3

#line 299 3

// Spelled out twice rather than through a type macro, so the declaration reads as a sampler even to a
// scan that does not expand macros.
#line 316 3

#line 341 3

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

#line 451 3

// ------------------------------------------------------------------------------------------------
// Fragment helpers
// ------------------------------------------------------------------------------------------------

#line 457 3

// 0..1 texture coordinate of the current fragment on a screen-sized target.
vec2 enigmaScreenUV() {
    return gl_FragCoord.xy / max(vec2(viewWidth, viewHeight), vec2(1.0));
}

#line 464 3

#line 1 5
// common.glsl: small shared utilities, turning block IDs into material classes and sRGB texels
// into linear colour, plus the power and luma helpers every other library uses.
//
// Depends on /include/core.glsl (constants, `enigmaLuma`) and /include/rt_formats.glsl (masks).

#line 1 6
// rt_formats.glsl: the render-target contract of EnigmaDefault, turned into const directives
// (formats and clear colours) plus the names every program uses for the G-buffer channels.
//
// The directives sit in a comment because their values (`RGBA16F`) are not GLSL; the build reads
// them line by line from any fragment source that includes this file, as Iris does.
//
// | target       | format  | clear     | content                                                   |
// |--------------|---------|-----------|-----------------------------------------------------------|
// | colortex0    | RGBA16F | fog       | HDR scene colour (linear, 1.0 = white lit by the noon sun)|
// | colortex1    | RGBA8   | 0,0,0,0   | albedo rgb (sRGB-encoded), a = 1 where opaque geometry    |
// | colortex2    | RGBA16F | 0,0,0,0   | view-space normal xyz, w = material mask (an integer)     |
// | colortex3    | RGBA8   | 0,0,0,0   | r block light, g sky light, b vertex AO, a emission       |
// | colortex4    | RGBA16F | 0,0,0,0   | bloom tile atlas (composite4)                             |
// | colortex5    | RGBA16F | 0,0,0,0   | water tint rgb, a = water mask (gbuffers_water)           |
// | colortex6    | RGBA16F | (none)    | lit opaque scene for reflections (deferred1)              |
// | colortex7    | RG16F   | (none)    | cloud depth: transmittance, distance (deferred1, clouds)  |
// | shadowcolor0 | RGBA8   | 1,1,1,1   | tint of light through translucent casters, with caustics  |
// | shadowcolor1 | RGBA8   | 1,1,1,1   | colour of light under water; a = caustic focus / 2        |
//
// shadowtex0 holds every caster, shadowtex1 only opaque ones. Both are plain `sampler2D` (no
// hardware filtering): lib/shadow.glsl compares depths itself, so any program may read them.

/*
const int colortex0Format = RGBA16F;
const int colortex1Format = RGBA8;
const int colortex2Format = RGBA16F;
const int colortex3Format = RGBA8;
const int colortex4Format = RGBA16F;
const int colortex5Format = RGBA16F;
const vec4 colortex1ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const vec4 colortex2ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const vec4 colortex3ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const vec4 colortex4ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const vec4 colortex5ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const int shadowcolor0Format = RGBA8;
const int shadowcolor1Format = RGBA8;
const vec4 shadowcolor0ClearColor = vec4(1.0, 1.0, 1.0, 1.0);
const vec4 shadowcolor1ClearColor = vec4(1.0, 1.0, 1.0, 1.0);
*/

// Material masks in colortex2.w (stored as the integer itself, not divided by 255).
const float MASK_SKY = 0.0;
const float MASK_TERRAIN = 1.0;
const float MASK_FOLIAGE = 2.0;
const float MASK_WATER = 3.0;
const float MASK_GLASS = 4.0;
const float MASK_EMISSIVE = 5.0;

// Read a mask back: RGBA16F holds small integers exactly, the rounding only guards filtering.
int decodeMask(float stored) {
    return int(stored + 0.5);
}
#line 8 5

// World positions for patterns (clouds, caustics, waves): x and z wrap every WORLD_WRAP blocks.
// A float32 world position 30,000,000 blocks out (the world border) has a step of 2 blocks, so
// `playerPos + cameraPosition` would turn those patterns into blocks there. The camera's integer
// part wraps exactly as an integer (cameraPositionInt), and the fraction and the player-space
// offset stay small: the same view gives the same pattern anywhere in the world. The remainder
// keeps the sign of the coordinate, so within WORLD_WRAP blocks of the origin (both sides)
// nothing changes; 30,000,000 is a multiple of WORLD_WRAP, and crossing another multiple shifts
// the patterns once.
const int WORLD_WRAP = 10000;

int wrapWorld(int v) {
    int a = abs(v);
    int r = a - (a / WORLD_WRAP) * WORLD_WRAP;
    return v < 0 ? -r : r;
}

// The camera's world position with x and z wrapped (see WORLD_WRAP).
vec3 wrappedCameraPosition() {
    return vec3(float(wrapWorld(cameraPositionInt.x)), float(cameraPositionInt.y),
                float(wrapWorld(cameraPositionInt.z))) + cameraPositionFract;
}

// A player-space position as a wrapped world position (see WORLD_WRAP).
vec3 patternWorldPosition(vec3 playerPos) {
    return playerPos + wrappedCameraPosition();
}

// Material IDs from block.properties: the tens digit is the class, the units digit the variant.
const int MAT_STONE = 10;
const int MAT_SOIL = 11;
const int MAT_SAND = 12;
const int MAT_LEAVES = 20;
const int MAT_SHORT_GRASS = 21;
const int MAT_WATER = 30;
const int MAT_GLASS = 40;
const int MAT_ICE = 41;
const int MAT_GLOWSTONE = 50;
const int MAT_TORCH = 51;

// `mc_Entity.x` arrives as a float; -1 (unmapped) must not round to 0.
int materialId(float entity) {
    return int(floor(entity + 0.5));
}

// G-buffer mask of a material ID (rt_formats.glsl): unmapped and unknown blocks are terrain.
float materialMask(int id) {
    if (id < 10 || id >= 60) {
        return MASK_TERRAIN;
    }
    return float(id / 10);
}

float saturate(float x) {
    return clamp(x, 0.0, 1.0);
}

vec3 saturate(vec3 x) {
    return clamp(x, vec3(0.0), vec3(1.0));
}

float pow2(float x) {
    return x * x;
}

float pow4(float x) {
    float x2 = x * x;
    return x2 * x2;
}

float pow5(float x) {
    return pow4(x) * x;
}

float luma(vec3 rgb) {
    return enigmaLuma(rgb);
}

// The exact sRGB transfer function, not a 2.2 gamma: dark albedo keeps its shape.
vec3 srgbToLinear(vec3 c) {
    vec3 lo = c / 12.92;
    vec3 hi = pow((c + 0.055) / 1.055, vec3(2.4));
    return mix(lo, hi, step(vec3(0.04045), c));
}

vec3 linearToSrgb(vec3 c) {
    c = max(c, vec3(0.0));
    vec3 lo = c * 12.92;
    vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(lo, hi, step(vec3(0.0031308), c));
}

// Unit vectors of the celestial bodies and the zenith, in view space.
vec3 sunDirection() {
    return enigmaSafeNormalize(sunPosition);
}

vec3 moonDirection() {
    return enigmaSafeNormalize(moonPosition);
}

vec3 upDirection() {
    return enigmaSafeNormalize(upPosition);
}

vec3 shadowLightDirection() {
    return enigmaSafeNormalize(shadowLightPosition);
}

// Height of the sun above the horizon as a sine: 1 at the zenith, 0 on the horizon, < 0 below.
float sunHeight() {
    return dot(sunDirection(), upDirection());
}
#line 1 7
// atmosphere.glsl: an analytic sky, turning a view direction and the sun's position into linear
// HDR sky colour, and the sun's height into the colour of direct sun and moon light.
//
// Not a scattering simulation: a zenith-to-horizon gradient between day and night palettes, a
// warm band around a low sun, a darker haze below the horizon and an overcast grey in rain.
// Direct light is reddened by an air-mass term, so a low sun lights the world orange.
// All directions are unit vectors in view space.

#line 12 7

const vec3 SKY_DAY_ZENITH = vec3(0.13, 0.30, 0.78);
const vec3 SKY_DAY_HORIZON = vec3(0.52, 0.68, 0.95);
const vec3 SKY_NIGHT_ZENITH = vec3(0.0025, 0.0040, 0.0110);
const vec3 SKY_NIGHT_HORIZON = vec3(0.0070, 0.0100, 0.0200);
// Colour of the band around a low sun, and how bright it gets at its peak.
const vec3 SKY_SUNSET_COLOR = vec3(1.0, 0.33, 0.07);
const float SKY_SUNSET_BRIGHTNESS = 1.5;
// Overcast sky under full rain: the clear sky's luma times this, slightly blue.
const vec3 SKY_RAIN_TINT = vec3(0.85, 0.90, 1.0);
const float SKY_RAIN_DIM = 0.7;

// Direct light at noon, in the HDR scale of colortex0 (1.0 = diffuse white that looks white).
const float SUN_ILLUMINANCE = 3.2;
const vec3 SUN_COLOR = vec3(1.0, 0.97, 0.92);
// Per-channel optical depth of one air mass: blue is scattered out first, so low sun is red.
const vec3 AIR_EXTINCTION = vec3(0.045, 0.105, 0.25);
const vec3 MOON_ILLUMINANCE = vec3(0.07, 0.09, 0.15);

// 0 at night, 1 by day; the transition spans the sun a little below to well above the horizon.
float dayFactor() {
    return smoothstep(-0.12, 0.25, sunHeight());
}

// Peaks while the sun sits on the horizon, fading a few degrees above and below it.
float twilightFactor() {
    return exp(-pow2(sunHeight() / 0.2));
}

// Fraction of the sun's light that survives the atmosphere along its path, per channel, relative
// to the path at the zenith (so the noon sun keeps SUN_COLOR).
vec3 sunTransmittance() {
    float airMass = 1.0 / (max(sunHeight(), 0.0) + 0.12) - 1.0 / 1.12;
    return SUN_COLOR * exp(-AIR_EXTINCTION * airMass);
}

// Direct sunlight: coloured by transmittance, gone once the sun is below the horizon.
vec3 sunIrradiance() {
    return SUN_ILLUMINANCE * sunTransmittance() * smoothstep(-0.04, 0.08, sunHeight());
}

// Direct moonlight, scaled by the phase: full at moonPhase 0, nearly gone at the new moon (4).
vec3 moonIrradiance() {
    float height = dot(moonDirection(), upDirection());
    float phase = 0.5 + 0.5 * cos(float(moonPhase) * (TAU / 8.0));
    return MOON_ILLUMINANCE * mix(0.15, 1.0, phase) * smoothstep(-0.04, 0.1, height);
}

// The light that casts this frame's shadows: the sun by day, the moon by night.
vec3 directIrradiance() {
    bool sunIsLight = dot(shadowLightDirection(), sunDirection()) > 0.0;
    vec3 light = sunIsLight ? sunIrradiance() : moonIrradiance();
    return light * (1.0 - 0.85 * rainStrength);
}

// Clear or overcast sky colour seen along `viewDir`.
vec3 atmosphereColor(vec3 viewDir) {
    vec3 up = upDirection();
    float height = dot(viewDir, up);
    float above = max(height, 0.0);
    // 1 on the horizon, 0 at the zenith; the power keeps most of the dome zenith-coloured.
    float horizon = pow(1.0 - above, 4.0);
    vec3 day = mix(SKY_DAY_ZENITH, SKY_DAY_HORIZON, horizon);
    vec3 night = mix(SKY_NIGHT_ZENITH, SKY_NIGHT_HORIZON, horizon);
    float dayMix = dayFactor();
    vec3 color = mix(night, day, dayMix);

    // Sunset warmth: a band along the horizon, wrapping all round but brightest towards the sun.
    float twilight = twilightFactor() * SUNSET_WARMTH;
    float towardSun = dot(viewDir, sunDirection()) * 0.5 + 0.5;
    float band = pow(1.0 - above, 2.5) * (0.2 + 0.8 * pow(towardSun, 3.0));
    float warmth = twilight * band;
    // The band lights a dark sky too, so it is added, and it drains blue from the horizon.
    color = mix(color, color * vec3(1.0, 0.75, 0.6), saturate(warmth * 1.5));
    color += SKY_SUNSET_COLOR * SKY_SUNSET_BRIGHTNESS * warmth * (0.3 + 0.7 * dayMix);

    // Below the horizon: a darker haze, so the horizon line reads even without terrain.
    color *= mix(1.0, 0.45, smoothstep(0.0, -0.4, height));

    float grey = luma(color) * SKY_RAIN_DIM;
    color = mix(color, grey * SKY_RAIN_TINT, rainStrength * 0.85);
    return max(color, vec3(0.0));
}

// Light the open sky sheds on an upward-facing surface: the dome's average, estimated from the
// zenith and horizon colours.
vec3 skyAmbientColor() {
    vec3 up = upDirection();
    vec3 zenith = atmosphereColor(up);
    vec3 side = atmosphereColor(enigmaSafeNormalize(cross(up, vec3(1.0, 0.0, 0.0)) + up * 0.15));
    return zenith * 0.6 + side * 0.4;
}
#line 1 8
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

#line 18 8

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
#line 1 9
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

#line 15 9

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
#line 100 9
    color = lottesCurve(color);
#line 104 9
    color = srgbEncode(color);
#line 106 9
    color = tonemapDarkLift(color);
    color = tonemapWhiteCompression(color);
    color = tonemapDarkDesaturation(color);
#line 111 9
    color = colorGrade(color);
#line 113 9
    return clamp(color, 0.0, 1.0);
}
#line 16 1

in vec2 texcoord;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor;

void main() {
    vec3 color = texelFetch(colortex0, ivec2(gl_FragCoord.xy), 0).rgb;
#line 25 1
    vec3 bloom = bloomGather(colortex4, texcoord, vec2(viewWidth, viewHeight));
    // Darkness: night, rain and being shut away from the sky (eye sky light) all raise the bloom.
    float eyeSky = float(eyeBrightnessSmooth.y) / 240.0;
    float darkness = 1.0 - dayFactor() * eyeSky * (1.0 - 0.5 * rainStrength);
    color = mix(color, bloom, bloomAmount(darkness));
#line 31 1
    outColor = vec4(tonemap(color), 1.0);
}
