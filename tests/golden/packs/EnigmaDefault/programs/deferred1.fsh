#version 330 core
#line 1 0
#define ENIGMA 1
#define ENIGMA_STAGE_FRAGMENT 1
#define PPT_NONE 0
#define PPT_RAIN 1
#define PPT_SNOW 2
#line 2 1
// deferred1 (fragment): deferred lighting of the opaque G-buffer into colortex0 as linear HDR.
// Sun or moon light (diffuse, specular) through the filtered shadow map, sky and block light from
// the lightmap, ambient occlusion (vertex AO times SSAO), emission, and distance fog towards the
// sky. Pixels without geometry (depth 1) keep the sky that gbuffers_skybasic drew, seen through
// the volumetric clouds (lib/clouds.glsl).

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
#line 9 1
#define ENIGMA_USE_COLORTEX0
#define ENIGMA_USE_COLORTEX1
#define ENIGMA_USE_COLORTEX2
#define ENIGMA_USE_COLORTEX3
#define ENIGMA_USE_DEPTHTEX0
#line 15 1
#define ENIGMA_USE_SHADOWTEX0
#define ENIGMA_USE_SHADOWTEX1
#define ENIGMA_USE_SHADOWCOLOR0
#define ENIGMA_USE_SHADOWCOLOR1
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
#line 245 3
uniform sampler2D colortex1;
#line 248 3
uniform sampler2D colortex2;
#line 251 3
uniform sampler2D colortex3;
#line 289 3

#line 291 3
uniform sampler2D depthtex0;               // all geometry so far
#line 299 3

// Spelled out twice rather than through a type macro, so the declaration reads as a sampler even to a
// scan that does not expand macros.
#line 306 3
uniform sampler2D shadowtex0;
#line 313 3
uniform sampler2D shadowtex1;
#line 316 3

#line 318 3
uniform sampler2D shadowcolor0;
#line 321 3
uniform sampler2D shadowcolor1;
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
#line 1 6
// common.glsl: small shared utilities, turning block IDs into material classes and sRGB texels
// into linear colour, plus the power and luma helpers every other library uses.
//
// Depends on /include/core.glsl (constants, `enigmaLuma`) and /include/rt_formats.glsl (masks).

#line 8 6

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
// noise.glsl: procedural noise, turning pixel or world coordinates into repeatable pseudo-random
// values: interleaved gradient noise for dithering sample patterns, integer hashes, value noise
// and Vogel-disc points. (The caustics and the cloud cover come from a texture: lib/cloudWater.glsl.)
//
// Everything is computed, nothing is read from `noisetex`, so the results do not depend on the
// noise texture's size or filtering.

#line 9 7

// Interleaved gradient noise (Jimenez, "Next Generation Post Processing in Call of Duty:
// Advanced Warfare", 2014): a per-pixel value in [0, 1) whose neighbours differ as much as
// possible, so a pattern rotated by it looks like fine grain instead of banding.
float interleavedGradientNoise(vec2 pixel) {
    return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}

// A 32-bit integer mixer (xor-shift-multiply rounds, "lowbias32"); every input bit affects
// every output bit, which sine-based hashes do not guarantee on GPUs with low-precision `sin`.
uint hashUint(uint x) {
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

float hashToFloat(uint h) {
    return float(h >> 8u) * (1.0 / 16777216.0);
}

// Hash of an integer lattice point, in [0, 1).
float hash12(ivec2 p) {
    return hashToFloat(hashUint(uint(p.x) * 0x9e3779b9u ^ hashUint(uint(p.y))));
}

float hash13(ivec3 p) {
    return hashToFloat(hashUint(uint(p.x) * 0x9e3779b9u ^ hashUint(uint(p.y) * 0x85ebca6bu ^ hashUint(uint(p.z)))));
}

// Value noise on the unit lattice with a smooth (quintic) fade, in [0, 1).
float valueNoise(vec2 p) {
    vec2 cell = floor(p);
    vec2 f = p - cell;
    vec2 u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
    ivec2 c = ivec2(cell);
    float a = hash12(c);
    float b = hash12(c + ivec2(1, 0));
    float d = hash12(c + ivec2(0, 1));
    float e = hash12(c + ivec2(1, 1));
    return mix(mix(a, b, u.x), mix(d, e, u.x), u.y);
}

// Three octaves of value noise, normalised back to [0, 1).
float fbm3(vec2 p) {
    float sum = valueNoise(p) * 0.5714;
    sum += valueNoise(p * 2.03 + 17.3) * 0.2857;
    sum += valueNoise(p * 4.01 + 41.7) * 0.1429;
    return sum;
}

// Point `index` of `count` on a Vogel (golden-angle) spiral in the unit disc, turned by
// `rotation` radians: evenly spread for any count, and a fresh rotation per pixel hides the pattern.
vec2 vogelDisk(int index, int count, float rotation) {
    const float GOLDEN_ANGLE = 2.39996323;
    float r = sqrt((float(index) + 0.5) / float(count));
    float theta = float(index) * GOLDEN_ANGLE + rotation;
    return r * vec2(cos(theta), sin(theta));
}
#line 1 8
// atmosphere.glsl: an analytic sky, turning a view direction and the sun's position into linear
// HDR sky colour, and the sun's height into the colour of direct sun and moon light.
//
// Not a scattering simulation: a zenith-to-horizon gradient between day and night palettes, a
// warm band around a low sun, a darker haze below the horizon and an overcast grey in rain.
// Direct light is reddened by an air-mass term, so a low sun lights the world orange.
// All directions are unit vectors in view space.

#line 12 8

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
#line 1 9
// skyGlare.glsl: the halo of scattered light around the sun and moon, turning a view direction
// into HDR glare added on top of the sky (and of distant fog).
//
// Three lobes per body: a tight core, a halo and a wide aureole. Rain widens every lobe (lower
// exponents, lower peaks), dims the glare to SUN_GLARE_VISFACTOR of its clear-sky strength, and
// greys its colour; a low sun's glare is larger and warmer, as light crosses more air.

#line 12 9

// Lobe exponents in clear weather and under full rain, and lobe weights.
const vec3 GLARE_EXPONENT_CLEAR = vec3(1400.0, 90.0, 8.0);
const vec3 GLARE_EXPONENT_RAIN = vec3(300.0, 18.0, 2.5);
const vec3 GLARE_WEIGHT = vec3(2.0, 0.45, 0.18);
const vec3 MOON_GLARE_COLOR = vec3(0.05, 0.065, 0.1);

// Sum of the lobes at `cosAngle` from the body. A widened lobe gives up peak height for its
// width (weight times the square root of the exponent ratio), so widening spreads the glare
// rather than adding light to the sky.
float glareLobes(float cosAngle, float rain, float twilightBoost) {
    float c = max(cosAngle, 0.0);
    vec3 exponent = mix(GLARE_EXPONENT_CLEAR, GLARE_EXPONENT_RAIN, rain) / twilightBoost;
    vec3 weight = GLARE_WEIGHT * sqrt(exponent / GLARE_EXPONENT_CLEAR);
    vec3 lobes = pow(vec3(c), exponent) * weight;
    return lobes.x + lobes.y + lobes.z;
}

// Glare seen along `viewDir` (view space, unit).
vec3 skyGlare(vec3 viewDir) {
#line 33 9
    float rain = rainStrength;
    float strength = SUN_GLARE_STRENGTH * mix(1.0, SUN_GLARE_VISFACTOR, rain);
    // A low sun's glare spreads: the exponents shrink by up to half at the horizon.
    float boost = 1.0 + twilightFactor();

    float sunVisible = smoothstep(-0.1, 0.04, sunHeight());
    vec3 sunColor = sunTransmittance() * (1.0 + 0.6 * twilightFactor());
    sunColor = mix(sunColor, vec3(luma(sunColor)), rain * 0.85);
    vec3 glare = sunColor * glareLobes(dot(viewDir, sunDirection()), rain, boost) * sunVisible;

    float moonVisible = smoothstep(-0.1, 0.04, dot(moonDirection(), upDirection()));
    vec3 moonColor = mix(MOON_GLARE_COLOR, vec3(luma(MOON_GLARE_COLOR)), rain * 0.85);
    glare += moonColor * glareLobes(dot(viewDir, moonDirection()), rain, 1.0) * moonVisible;
    return glare * strength;
#line 50 9
}

// Sky colour with glare: what distant fog fades towards.
vec3 skyWithGlare(vec3 viewDir) {
    return atmosphereColor(viewDir) + skyGlare(viewDir);
}
#line 1 10
// shadow.glsl: the distorted shadow map, turning a player-space position and normal into the
// light that reaches it from the sun or moon (0 = shadowed, 1 = lit, tinted through translucent
// casters).
//
// The shadow pass (program/shadow.vsh) writes the map through `distortShadowClip`; every reader
// goes through the same function, so the two always agree. The distortion crowds texels near the
// camera: clip position p is divided by mix(1, |p|, SHADOW_DISTORTION), which magnifies the
// centre by 1 / (1 - SHADOW_DISTORTION) and leaves the map's edge where it was. Depth is
// compressed to SHADOW_Z_SCALE of its range, which keeps the slope-dependent depth error of the
// magnified centre inside the bias.
//
// Reading needs `ENIGMA_USE_SHADOWTEX0`, `ENIGMA_USE_SHADOWTEX1` (and `ENIGMA_USE_SHADOWCOLOR0`
// for tinted light, `ENIGMA_USE_SHADOWCOLOR1` for the light colour under water) defined before
// core.glsl; without them only the geometry helpers exist.

#line 20 10

// Share of the projection's depth range the map keeps.
const float SHADOW_Z_SCALE = 0.2;
// Depth difference, in blocks, over which the depth compare goes from lit to shadowed: a soft
// compare instead of a step, so a filter tap straddling an edge gives a partial value.
const float SHADOW_SOFT_COMPARE_BLOCKS = 0.25;
// Normal offset, in texels of the local map resolution, at NdotL = 1 and at grazing light.
const float SHADOW_NORMAL_BIAS_MIN = 1.2;
const float SHADOW_NORMAL_BIAS_MAX = 3.5;
// Extra offset per block of distance: far fragments are seen at lower screen resolution, so a
// texel of acne there covers more pixels.
const float SHADOW_BIAS_PER_BLOCK = 0.004;
// Rain spreads the filter and lifts the shadows: overcast light comes from everywhere.
const float SHADOW_RAIN_SOFTEN = 2.5;
const float SHADOW_RAIN_LIFT = 0.6;

// Magnification denominator at undistorted clip position `xy` (1 at the map's edge).
float shadowDistortionFactor(vec2 xy) {
    return mix(1.0, length(xy), SHADOW_DISTORTION);
}

// Shadow clip position -> the position stored in the map. Orthographic, so w stays 1.
vec3 distortShadowClip(vec3 clip) {
    return vec3(clip.xy / shadowDistortionFactor(clip.xy), clip.z * SHADOW_Z_SCALE);
}

// Player-space position -> undistorted shadow clip position.
vec3 playerToShadowClip(vec3 playerPos) {
    vec4 shadowView = shadowModelView * vec4(playerPos, 1.0);
    return (shadowProjection * shadowView).xyz;
}

// Player-space position -> (uv, depth) in the distorted map, each in 0..1.
vec3 playerToShadowScreen(vec3 playerPos) {
    return distortShadowClip(playerToShadowClip(playerPos)) * 0.5 + 0.5;
}

// World size of one shadow texel at undistorted clip position `xy`, in blocks.
float shadowTexelBlocks(vec2 xy) {
    // Half the map's width in blocks (orthographic projection: column 0 scales x by 1/half).
    float halfExtent = 1.0 / max(abs(shadowProjection[0][0]), EPSILON);
    float d = shadowDistortionFactor(xy);
    // Derivative of r / mix(1, r, k): the local magnification is (1 - k) / d^2.
    float magnification = (1.0 - SHADOW_DISTORTION) / max(d * d, EPSILON);
    return 2.0 * halfExtent / float(shadowMapResolution) / max(magnification, EPSILON);
}

// Window-depth units per block along the light direction, after the Z compression.
float shadowDepthPerBlock() {
    return 0.5 * SHADOW_Z_SCALE * abs(shadowProjection[2][2]);
}

// Shadow fade towards the shadow distance: 1 inside, 0 at and beyond `shadowDistance`.
float shadowFade(vec3 playerPos) {
    return clamp((shadowDistance - length(playerPos)) / SHADOW_FADE_BLOCKS, 0.0, 1.0);
}

// Normal-offset position for the lookup: along the surface normal by a few local texels, more
// where the light grazes the surface (NdotL near 0) and further from the camera.
vec3 shadowBiasedPosition(vec3 playerPos, vec3 playerNormal, float NdotL) {
    vec3 clip = playerToShadowClip(playerPos);
    float texel = shadowTexelBlocks(clip.xy);
    float slope = 1.0 - clamp(NdotL, 0.0, 1.0);
    float offset = texel * mix(SHADOW_NORMAL_BIAS_MIN, SHADOW_NORMAL_BIAS_MAX, slope);
    offset += length(playerPos) * SHADOW_BIAS_PER_BLOCK;
    return playerPos + playerNormal * offset;
}

#line 89 10

// 1 where the stored depth is behind `depth` (lit), 0 well in front of it, soft in between.
float softDepthCompare(float stored, float depth, float sharpness) {
    return clamp((stored - depth) * sharpness + 1.0, 0.0, 1.0);
}

// Light through one map texel: full where nothing is in front, the translucent caster's colour
// where only a translucent caster is in front, none behind an opaque one.
vec3 shadowTap(vec2 uv, float depth, float sharpness) {
    float open = softDepthCompare(texture(shadowtex0, uv).r, depth, sharpness);
    float opaque = softDepthCompare(texture(shadowtex1, uv).r, depth, sharpness);
#line 102 10
    vec3 tint = texture(shadowcolor0, uv).rgb;
    return vec3(open) + max(opaque - open, 0.0) * tint;
#line 106 10
    return vec3(open);
}

// Filtered light at a player-space position: SHADOW_PCF_SAMPLES taps (1 = one hard tap; 2 to 16
// on a Vogel disc turned by interleaved gradient noise), widened with distance (up to twice the
// radius at the shadow distance, where each texel covers more ground and a hard edge would show
// its steps) and by rain (overcast light), lifted by rain, faded out
// over the last SHADOW_FADE_BLOCKS before the shadow distance. `fallback` is the light assumed
// beyond the map (e.g. from the sky lightmap, so caves stay dark).
vec3 shadowLight(vec3 playerPos, vec3 playerNormal, float NdotL, vec2 pixel, float fallback) {
    float fade = shadowFade(playerPos);
    if (fade <= 0.0) {
        return vec3(fallback);
    }
    vec3 biased = shadowBiasedPosition(playerPos, playerNormal, NdotL);
    vec3 clip = playerToShadowClip(biased);
    vec3 pos = distortShadowClip(clip) * 0.5 + 0.5;
    if (any(lessThan(pos.xy, vec2(0.0))) || any(greaterThan(pos.xy, vec2(1.0)))) {
        return vec3(fallback);
    }
    float sharpness = 1.0 / max(SHADOW_SOFT_COMPARE_BLOCKS * shadowDepthPerBlock(), EPSILON);
    vec3 light;
#line 131 10
    float texelUv = 1.0 / float(shadowMapResolution);
    float distanceShare = clamp(length(playerPos) / shadowDistance, 0.0, 1.0);
    float radius = SHADOW_SOFTNESS * texelUv * (1.0 + distanceShare) * (1.0 + rainStrength * SHADOW_RAIN_SOFTEN);
    float rotation = interleavedGradientNoise(pixel) * TAU;
    light = vec3(0.0);
    for (int i = 0; i < SHADOW_PCF_SAMPLES; i++) {
        vec2 offset = vogelDisk(i, SHADOW_PCF_SAMPLES, rotation) * radius * 1.5;
        light += shadowTap(pos.xy + offset, pos.z, sharpness);
    }
    light /= float(SHADOW_PCF_SAMPLES);
#line 142 10
    light = mix(light, vec3(1.0), rainStrength * SHADOW_RAIN_LIFT);
    return mix(vec3(fallback), light, fade);
}

// Colour of the light around a point under water or behind glass (shadowcolor1), white where no
// translucent caster lies between it and the light. One tap: it tints ambient light, which is
// soft anyway.
vec3 submergedLightColor(vec3 playerPos) {
#line 151 10
    vec3 pos = playerToShadowScreen(playerPos);
    if (any(lessThan(pos.xy, vec2(0.0))) || any(greaterThan(pos.xy, vec2(1.0)))) {
        return vec3(1.0);
    }
    float sharpness = 1.0 / max(SHADOW_SOFT_COMPARE_BLOCKS * shadowDepthPerBlock(), EPSILON);
    // A small lift keeps the surface itself from counting as covered.
    float depth = pos.z - 0.5 * shadowDepthPerBlock();
    float open = softDepthCompare(texture(shadowtex0, pos.xy).r, depth, sharpness);
    float opaque = softDepthCompare(texture(shadowtex1, pos.xy).r, depth, sharpness);
    float covered = max(opaque - open, 0.0) * shadowFade(playerPos);
    return mix(vec3(1.0), texture(shadowcolor1, pos.xy).rgb, covered);
#line 165 10
}

#line 1 11
// lighting.glsl: surface lighting terms, turning normals, light and view directions, lightmap
// levels and material classes into diffuse, specular, block-light and ambient light.
//
// Diffuse is wrapped Lambert or half Lambert (DIFFUSE_MODEL); specular is normalised Blinn-Phong
// or GGX (Trowbridge-Reitz distribution, Smith-Schlick visibility, Schlick Fresnel;
// SPECULAR_MODEL). Lightmap levels are 0..1 (colortex3.rg).

#line 11 11

// Wrapped Lambert: light reaches this far past the terminator (in units of NdotL).
const float DIFFUSE_WRAP = 0.3;
// Foliage passes light through: the share of diffuse that ignores the leaf's orientation.
const float FOLIAGE_TRANSLUCENCY = 0.55;
// Reflectance at normal incidence of every non-metal in the scene.
const float DIELECTRIC_F0 = 0.04;

// Warm torch light and its brightness at light level 15.
const vec3 BLOCK_LIGHT_COLOR = vec3(1.0, 0.6, 0.3);
const float BLOCK_LIGHT_PEAK = 1.6;
// The dome's colour (atmosphere.glsl) is radiance seen in one direction; a surface gathers it from
// a whole hemisphere, and bounce light off the ground adds more.
const float SKY_AMBIENT_GAIN = 1.5;
// Ambient floor where neither sky nor block light reaches (deep caves), slightly blue.
const vec3 MIN_AMBIENT = vec3(0.010, 0.011, 0.014);
// Emissive blocks (colortex3.a) shine at this many times their albedo.
const float EMISSION_BRIGHTNESS = 4.0;

// Diffuse falloff with the angle to the light; NdotL unclamped (-1..1).
float diffuseTerm(float NdotL) {
#line 35 11
    float half_ = NdotL * 0.5 + 0.5;
    return half_ * half_;
#line 38 11
}

// Diffuse for a material mask: foliage adds light from behind, independent of its normal.
float surfaceDiffuse(float NdotL, float mask) {
    float diffuse = diffuseTerm(NdotL);
    if (decodeMask(mask) == int(MASK_FOLIAGE)) {
        diffuse = mix(diffuse, 0.5 + 0.5 * abs(NdotL), FOLIAGE_TRANSLUCENCY);
    }
    return diffuse;
}

// Schlick's approximation of the Fresnel reflectance.
float fresnelSchlick(float cosTheta, float f0) {
    return f0 + (1.0 - f0) * pow5(1.0 - saturate(cosTheta));
}

// Normalised Blinn-Phong, the exponent matched to the GGX roughness (alpha = roughness^2).
float specularBlinnPhong(vec3 N, vec3 V, vec3 L, float roughness) {
    vec3 H = enigmaSafeNormalize(L + V);
    float alpha = max(roughness * roughness, 0.02);
    float shininess = max(2.0 / (alpha * alpha) - 2.0, 1.0);
    float NdotL = max(dot(N, L), 0.0);
    float normalisation = (shininess + 8.0) / (8.0 * PI);
    float fresnel = fresnelSchlick(dot(H, V), DIELECTRIC_F0);
    return pow(max(dot(N, H), 0.0), shininess) * normalisation * fresnel * NdotL;
}

// GGX microfacet specular times NdotL (the factor that multiplies the light's irradiance).
float specularGGX(vec3 N, vec3 V, vec3 L, float roughness) {
    vec3 H = enigmaSafeNormalize(L + V);
    float NdotL = max(dot(N, L), 0.0);
    float NdotV = max(dot(N, V), 1e-3);
    float NdotH = max(dot(N, H), 0.0);
    float alpha = max(roughness * roughness, 0.02);
    float a2 = alpha * alpha;
    float denom = NdotH * NdotH * (a2 - 1.0) + 1.0;
    float distribution = a2 / (PI * denom * denom);
    // Smith with Schlick's k for analytic lights: k = (roughness + 1)^2 / 8.
    float k = pow2(roughness + 1.0) / 8.0;
    float visibility = NdotL / (NdotL * (1.0 - k) + k) * NdotV / (NdotV * (1.0 - k) + k);
    float fresnel = fresnelSchlick(dot(H, V), DIELECTRIC_F0);
    return distribution * visibility * fresnel / max(4.0 * NdotV * NdotL, 1e-4) * NdotL;
}

float specularTerm(vec3 N, vec3 V, vec3 L, float roughness) {
#line 86 11
    return specularGGX(N, V, L, roughness);
#line 88 11
}

// Perceptual roughness of a material class; rain polishes surfaces that face the open sky.
float surfaceRoughness(float mask, float wetAmount) {
    int m = decodeMask(mask);
    float roughness = m == int(MASK_FOLIAGE) ? 0.55 : (m == int(MASK_EMISSIVE) ? 0.45 : 0.8);
    return mix(roughness, 0.3, wetAmount);
}

// How wet a surface is: rain (`wetness`) on surfaces facing up under open sky.
float surfaceWetness(vec3 viewNormal, float skyLevel) {
    float up = saturate(dot(viewNormal, upDirection()));
    return wetness * smoothstep(0.85, 0.97, skyLevel) * mix(0.4, 1.0, up);
}

// Torch light at block-light level `level` (0..1): warm, falling off fast away from the source.
vec3 blockLight(float level) {
    return BLOCK_LIGHT_COLOR * BLOCK_LIGHT_PEAK * BLOCK_LIGHT_STRENGTH * pow(saturate(level), 4.0);
}

// Light from the sky dome at sky-light level `level`; `skyAmbient` from atmosphere.glsl.
vec3 skyLight(float level, vec3 skyAmbient) {
    return skyAmbient * SKY_AMBIENT_GAIN * AMBIENT_STRENGTH * pow(saturate(level), 3.0);
}

// Night vision lifts, blindness and darkness crush the ambient terms, as the engine does.
vec3 applyVisionEffects(vec3 light) {
    light = mix(light, max(light, vec3(0.35)), nightVision * 0.6);
    return light * (1.0 - 0.9 * max(blindness, darknessFactor));
}
#line 1 12
// ssao.glsl: screen-space ambient occlusion from depth alone, turning the depth buffer around a
// pixel into how much of its ambient light is blocked (1 = open, 0 = fully occluded).
//
// Each Poisson-disc offset is sampled on both sides of the pixel (+offset and -offset). On a
// plane the two depth differences cancel (perspective makes their sum lean towards "open"), in a
// crease or a corner both samples are nearer than the pixel and the pair occludes. A sample far
// nearer than the radius belongs to a foreground object and is ignored, so silhouettes get no
// halo. The disc's radius is a world size (SSAO_RADIUS blocks) projected at the pixel's distance,
// so it follows the field of view and shrinks with distance, within a pixel range. The result is
// raised to SSAO_INTENSITY.
//
// Needs `ENIGMA_USE_DEPTHTEX0` defined before core.glsl.

#line 18 12

#line 20 12

// Pairs are symmetric, so the points only need to cover a half disc's worth of directions;
// generated by best-candidate sampling with both p and -p counted as taken. The first four are
// the fast set, spread on their own.
const vec2 SSAO_DISC[12] = vec2[12](
    vec2(-0.8499, -0.5267), vec2(-0.5073, 0.8554), vec2(0.3842, -0.0964), vec2(-0.2444, -0.9532),
    vec2(0.9298, -0.3652), vec2(0.0998, 0.4058), vec2(-0.9359, -0.0838), vec2(-0.3026, 0.5013),
    vec2(-0.5148, -0.3007), vec2(-0.1273, 0.8806), vec2(0.5853, 0.7963), vec2(0.6623, -0.5577)
);

// Screen radius limits, in pixels: below two pixels the pairs see only their own texel, above a
// sixth of the screen the taps stop being local.
const float SSAO_MIN_RADIUS_PX = 2.0;
const float SSAO_MAX_RADIUS_FRACTION = 0.16;
// Occlusion fades out towards this distance, in blocks (depth precision and radius limits).
const float SSAO_FADE_DISTANCE = 96.0;

float ssaoLinearDepth(vec2 uv) {
    return enigmaLinearizeDepth(texture(depthtex0, uv).r);
}

// Ambient visibility at `uv` whose linear depth is `centerDistance`, dithered by `noise` (0..1).
float ambientOcclusion(vec2 uv, float centerDistance, float noise) {
    vec2 screen = vec2(viewWidth, viewHeight);
    // Projected radius: view-space size times the projection's focal scale over distance.
    vec2 radius = SSAO_RADIUS * 0.5 * vec2(gbufferProjection[0][0], gbufferProjection[1][1]) / max(centerDistance, near);
    vec2 minRadius = SSAO_MIN_RADIUS_PX / screen;
    radius = clamp(radius, minRadius, vec2(SSAO_MAX_RADIUS_FRACTION * screen.y) / screen);

    float angle = noise * TAU;
    mat2 rotation = mat2(cos(angle), sin(angle), -sin(angle), cos(angle));
    // Pull samples towards the centre with the noise too, so rings do not show.
    float scale = 0.6 + 0.4 * fract(noise * 7.31);

    float occlusion = 0.0;
    for (int i = 0; i < SSAO_SAMPLES; i++) {
        vec2 offset = rotation * SSAO_DISC[i] * radius * scale;
        float front = centerDistance - ssaoLinearDepth(uv + offset);
        float back = centerDistance - ssaoLinearDepth(uv - offset);
        // A foreground sample (much nearer than the radius) says nothing about this surface.
        front *= 1.0 - smoothstep(SSAO_RADIUS, SSAO_RADIUS * 2.5, front);
        back *= 1.0 - smoothstep(SSAO_RADIUS, SSAO_RADIUS * 2.5, back);
        occlusion += saturate((front + back) / SSAO_RADIUS);
    }
    float visibility = 1.0 - occlusion / float(SSAO_SAMPLES);
    visibility = mix(visibility, 1.0, smoothstep(SSAO_FADE_DISTANCE * 0.6, SSAO_FADE_DISTANCE, centerDistance));
    return pow(saturate(visibility), SSAO_INTENSITY);
}

#line 1 13
// clouds.glsl: volumetric clouds, turning a view ray from the camera and the sky behind it into
// the sky seen through a ray-marched cloud layer, plus how much of the layer a ray crosses (the
// cloud-depth output that composite1 uses to stop light shafts and the rainbow at cloud bodies).
//
// The layer is a slab from `cloudHeight` up CLOUD_THICKNESS blocks. Its coverage is a 2D texture
// lookup (cloud-water.png: blue = cover, green = finer detail) drifting with the wind, cut by an
// 8th-power threshold so the edges are sharp and the insides flat, thickened by rain, and shaped by
// a height gradient (flat bases, rounded tops). Along the view ray CLOUD_SAMPLES steps accumulate
// Beer-Lambert extinction; at each step a short march towards the sun or moon gives self-shadowing,
// and a Henyey-Greenstein phase function makes the clouds bright around the sun (forward
// scattering). The layer fades into the sky with distance, so the horizon stays hazy.
//
// Programs that include this file need `cloudtex` bound to their stage (see lib/cloudWater.glsl).

#line 1 14
// cloudWater.glsl: world coordinates -> lookups in cloud-water.png, EnigmaDefault's one noise image
// (R caustic ridges, G cloud detail, B cloud cover; made by tools/make_cloud_water.py, sampled
// linearly with repeat per its .enigmeta sidecar).
//
// The sampler is declared here once, so the clouds and the caustics can share it in one program.
// A program that includes this file needs `texture.<stage>.cloudtex` bound for its stage in
// shaders.properties (gbuffers for the shadow pass, deferred, composite).

#line 10 14

uniform sampler2D cloudtex;

// Blocks covered by one repeat of the caustic channel (its 8×8 cells are ~2 blocks across).
const float CAUSTIC_TILE = 16.0;

// Caustics under a water surface at world position `xz` (blocks) and time `t` (seconds): two
// frequencies of the ridge pattern drifting apart and blended, 0 (dark) to 1 (bright ridge). The
// blend keeps the network of lines moving without ever repeating exactly.
float causticPattern(vec2 xz, float t) {
    vec2 uv = xz / CAUSTIC_TILE;
    float a = texture(cloudtex, uv + vec2(t * 0.021, t * 0.013)).r;
    float b = texture(cloudtex, uv * 1.37 + vec2(-t * 0.017, t * 0.024) + 0.43).r;
    return clamp((a + b) * 0.62, 0.0, 1.0);
}
#line 20 13

const float CLOUD_THICKNESS = 48.0;
// Blocks covered by one repeat of cloud-water.png (its cover channel has four features across) and
// the drift in blocks a second.
const float CLOUD_TILE = 880.0;
const vec2 CLOUD_WIND = vec2(4.0, 1.5);
// Share of the sky covered in clear weather and in full rain.
const float CLOUD_COVERAGE_CLEAR = 0.42;
const float CLOUD_COVERAGE_RAIN = 0.8;
// Extinction per block at full density; the march towards the light uses the same medium.
const float CLOUD_EXTINCTION = 0.09;
const int CLOUD_LIGHT_STEPS = 3;
const float CLOUD_LIGHT_STEP = 10.0;
// Forward-scattering asymmetry and the share of isotropic scattering mixed in.
const float CLOUD_FORWARD_G = 0.6;
const float CLOUD_ISOTROPIC = 0.35;
// Rays longer than this (blocks) see no clouds; the layer fades out well before it.
const float CLOUD_MAX_DISTANCE = 3000.0;
const float CLOUD_FADE_DISTANCE = 1600.0;

// Henyey-Greenstein phase function, normalised over the sphere.
float henyeyGreenstein(float cosTheta, float g) {
    float g2 = g * g;
    // Kept off zero on both uses: at g = 1 looking straight along the light the lobe is a delta,
    // and (1 - g2) / denom would be 0 / 0. For |g| <= 0.99 the clamp never acts.
    float denom = max(1.0 + g2 - 2.0 * g * cosTheta, 1e-4);
    return (1.0 - g2) / (4.0 * PI * denom * sqrt(denom));
}

// How much cloud stands over world position `xz` (0 clear … 1 full body), before the height
// gradient. The texture's cover value is cut at a threshold set by the weather; above it the body
// rises as 1 - (1 - x)^8, which is steep at the edge and flat inside: crisp, stylised outlines
// instead of the soft fringe a linear ramp gives.
float cloudBody(vec2 xz) {
    vec2 uv = (xz + CLOUD_WIND * frameTimeCounter) / CLOUD_TILE;
    float cover = texture(cloudtex, uv).b * 0.82 + texture(cloudtex, uv * 2.7 + 0.31).g * 0.18;
    float threshold = 1.0 - mix(CLOUD_COVERAGE_CLEAR, CLOUD_COVERAGE_RAIN, rainStrength);
    float x = saturate((cover - threshold) / max(1.0 - threshold, 1e-3));
    float edge = 1.0 - x;
    edge *= edge;
    edge *= edge;
    edge *= edge;
    return 1.0 - edge;
}

// Cloud density at a world position (0 outside the layer).
float cloudDensity(vec3 world) {
    float h = (world.y - cloudHeight) / CLOUD_THICKNESS;
    if (h <= 0.0 || h >= 1.0) {
        return 0.0;
    }
    float body = cloudBody(world.xz);
    // Height gradient: a quick rise at the base, a rounded, thinning top; thicker cover is taller.
    float top = mix(0.45, 1.0, body);
    float shape = smoothstep(0.0, 0.12, h) * (1.0 - smoothstep(top * 0.6, top, h));
    return body * shape;
}

// Light reaching a point inside the cloud from `lightDir` (world space): the cloud's own shadow.
float cloudLightTransmittance(vec3 world, vec3 lightDir) {
    float depth = 0.0;
    for (int i = 1; i <= CLOUD_LIGHT_STEPS; i++) {
        depth += cloudDensity(world + lightDir * (CLOUD_LIGHT_STEP * float(i)));
    }
    return exp(-depth * CLOUD_EXTINCTION * CLOUD_LIGHT_STEP);
}

// Sunlight (or moonlight) reaching world position `world` past the cloud layer above it, along
// `lightDir` (world space, unit): one lookup where the light's path crosses the layer's middle,
// with the optical depth of a full body there. Used for cloud shadows on the air (light shafts).
float cloudShadow(vec3 world, vec3 lightDir) {
    float mid = cloudHeight + CLOUD_THICKNESS * 0.5;
    if (world.y >= mid || lightDir.y < 0.02) {
        return 1.0;
    }
    float t = (mid - world.y) / lightDir.y;
    float body = cloudBody(world.xz + lightDir.xz * t);
    // A low light crosses the slab on a long slant; cap it so the shadow stays a cloud's, not a wall's.
    float path = min(CLOUD_THICKNESS * 0.6 / lightDir.y, CLOUD_THICKNESS * 3.0);
    float shadow = exp(-body * CLOUD_EXTINCTION * path);
    // Far crossings are lost in haze, as the visible layer is.
    return mix(1.0, shadow, exp(-t / CLOUD_FADE_DISTANCE));
}

// The colour `background` seen along the unit player-space direction `dir` through the clouds in
// front of it: the sky (`maxDistance` = CLOUD_MAX_DISTANCE) or geometry `maxDistance` blocks away,
// which hides the clouds behind it. `noise` (0..1) jitters the march start so the steps do not
// band. `depthInfo` receives the cloud
// depth: x = transmittance through the layer (1 = no cloud), y = the transmittance-weighted
// distance to the cloud matter in blocks (CLOUD_MAX_DISTANCE where there is none).
vec3 applyClouds(vec3 background, vec3 dir, float noise, float maxDistance, out vec2 depthInfo) {
    depthInfo = vec2(1.0, CLOUD_MAX_DISTANCE);
    vec3 eye = wrappedCameraPosition();
    float base = cloudHeight;
    float top = cloudHeight + CLOUD_THICKNESS;
    if (abs(dir.y) < 1e-4) {
        return background;
    }
    // Where the ray enters and leaves the slab.
    float tBase = (base - eye.y) / dir.y;
    float tTop = (top - eye.y) / dir.y;
    float tNear = max(min(tBase, tTop), 0.0);
    float tFar = min(max(tBase, tTop), min(maxDistance, CLOUD_MAX_DISTANCE));
    if (tFar <= tNear) {
        return background;
    }
    vec3 lightView = shadowLightDirection();
    vec3 lightDir = enigmaSafeNormalize(mat3(gbufferModelViewInverse) * lightView);
    vec3 lightColor = directIrradiance();
    vec3 ambient = skyAmbientColor();
    float phase = mix(henyeyGreenstein(dot(dir, lightDir), CLOUD_FORWARD_G), 1.0 / (4.0 * PI), CLOUD_ISOTROPIC);

    float stepLength = (tFar - tNear) / float(CLOUD_SAMPLES);
    float transmittance = 1.0;
    vec3 scattered = vec3(0.0);
    float weightedDistance = 0.0;
    for (int i = 0; i < CLOUD_SAMPLES; i++) {
        float t = tNear + (float(i) + noise) * stepLength;
        vec3 world = eye + dir * t;
        float density = cloudDensity(world);
        if (density <= 0.0) {
            continue;
        }
        float h = (world.y - base) / CLOUD_THICKNESS;
        float extinction = density * CLOUD_EXTINCTION;
        float stepTransmittance = exp(-extinction * stepLength);
        // Sun or moon light scattered here, plus sky light, brighter towards the cloud tops.
        vec3 light = lightColor * cloudLightTransmittance(world, lightDir) * phase * 4.0 * PI * 0.25;
        light += ambient * mix(0.35, 0.9, h);
        // Energy-conserving integration of the step (in-scattering over the step's extinction).
        scattered += transmittance * light * (1.0 - stepTransmittance);
        weightedDistance += t * transmittance * (1.0 - stepTransmittance);
        transmittance *= stepTransmittance;
        if (transmittance < 0.01) {
            break;
        }
    }
    float fade = exp(-tNear / CLOUD_FADE_DISTANCE);
    float covered = 1.0 - transmittance;
    if (covered > 1e-4) {
        depthInfo.y = weightedDistance / covered;
    }
    transmittance = mix(1.0, transmittance, fade);
    depthInfo.x = transmittance;
    scattered *= fade;
    return background * transmittance + scattered;
}
#line 1 15
// fog.glsl: distances through air or water -> fogged colours (border fog in air, squared-exponential
// wavelength-dependent fog underwater).

#line 6 15

// Underwater extinction per block for red, green and blue: red light dies within a few blocks, blue
// carries furthest, so distant things sink into blue-green.
const vec3 UNDERWATER_EXTINCTION = vec3(0.060, 0.030, 0.022);

// Colour of the water volume when lit by full daylight from above (linear HDR).
const vec3 UNDERWATER_FOG_COLOR = vec3(0.012, 0.075, 0.150);

// Fraction of colour that survives `dist` blocks of water, per channel: exp(-(k d)^2). The square
// keeps nearby things clear and then closes in quickly, like a murky lake rather than thin haze.
vec3 underwaterTransmittance(float dist) {
    vec3 kd = UNDERWATER_EXTINCTION * UNDERWATER_FOG_DENSITY * max(dist, 0.0);
    return exp(-kd * kd);
}

// Underwater fog over `color` (linear HDR) seen through `dist` blocks of water, the volume lit by
// `light` (0..1: sky light reaching the eye times daylight). The mix happens on square roots, a
// cheap gamma space, which lets the tint bite into midtones harder than a linear mix would.
vec3 applyUnderwaterFog(vec3 color, float dist, float light) {
    vec3 t = underwaterTransmittance(dist);
    vec3 fog = UNDERWATER_FOG_COLOR * (0.08 + 0.92 * clamp(light, 0.0, 1.0));
    vec3 g = mix(sqrt(fog), sqrt(max(color, vec3(0.0))), t);
    return g * g;
}

// Distance fog amount 0..1 at `dist` blocks, for terrain (deferred1) and water alike, so water and
// the shore behind it fade together: from DISTANCE_FOG_START of the render distance (less in rain) to all
// of it, squared so the onset is gentle.
const float DISTANCE_FOG_START = 0.55;
const float DISTANCE_FOG_START_RAIN = 0.2;

float distanceFogAmount(float dist) {
    float start = mix(DISTANCE_FOG_START, DISTANCE_FOG_START_RAIN, rainStrength) * far;
    float amount = smoothstep(start, far, dist);
    return amount * amount;
}
#line 31 1

in vec2 texcoord;

// colortex6: the same lit scene again, for gbuffers_water's reflections (water blends into
// colortex0, so it must not also sample it: that would be a feedback loop). colortex7: the cloud
// depth for composite1, only while there are volumetric clouds. Every pixel of both is written
// here, so neither needs a clear.
#line 39 1
/* RENDERTARGETS: 0,6,7 */
/*
const int colortex7Format = RG16F;
const bool colortex7Clear = false;
*/
#line 47 1
/*
const int colortex6Format = RGBA16F;
const bool colortex6Clear = false;
*/
layout(location = 0) out vec4 outColor0;
layout(location = 1) out vec4 outScene;
#line 54 1
layout(location = 2) out vec4 outCloudDepth;
#line 56 1

void writeOutputs(vec3 color, vec2 cloudDepth) {
    outColor0 = vec4(color, 1.0);
    outScene = vec4(color, 1.0);
#line 61 1
    outCloudDepth = vec4(cloudDepth, 0.0, 1.0);
#line 63 1
}

void main() {
    vec4 sky = texture(colortex0, texcoord);
    float depth = texture(depthtex0, texcoord).r;
    if (depth >= 1.0) {
        vec2 cloudDepth = vec2(1.0, 0.0);
#line 71 1
        vec3 skyDir = mat3(gbufferModelViewInverse) * enigmaSafeNormalize(enigmaScreenToView(vec3(texcoord, 1.0)));
        sky.rgb = applyClouds(sky.rgb, enigmaSafeNormalize(skyDir), interleavedGradientNoise(gl_FragCoord.xy),
                              CLOUD_MAX_DISTANCE, cloudDepth);
#line 75 1
        writeOutputs(sky.rgb, cloudDepth);
        return;
    }

    vec3 viewPos = enigmaScreenToView(vec3(texcoord, depth));
    vec3 playerPos = enigmaViewToPlayer(viewPos);
    vec3 viewDir = enigmaSafeNormalize(viewPos);
    float dist = length(viewPos);

    vec3 albedo = srgbToLinear(texture(colortex1, texcoord).rgb);
    vec4 normalMask = texture(colortex2, texcoord);
    vec4 lightData = texture(colortex3, texcoord);
    float mask = normalMask.w;
    vec3 N = enigmaSafeNormalize(normalMask.xyz);
    vec3 V = -viewDir;
    vec3 L = shadowLightDirection();
    float NdotL = dot(N, L);
    float blockLevel = lightData.r;
    float skyLevel = lightData.g;
    float vertexAo = lightData.b;
    float emission = lightData.a;
    bool foliage = decodeMask(mask) == int(MASK_FOLIAGE);

    // Wet surfaces are darker and glossier.
    float wet = surfaceWetness(N, skyLevel);
    albedo *= mix(1.0, 0.65, wet);

    // Beyond the shadow map, trust the sky lightmap: open ground is lit, caves are not.
    float openSky = smoothstep(0.8, 0.95, skyLevel);
    vec3 shadow = vec3(openSky);
#line 106 1
    vec3 playerNormal = mat3(gbufferModelViewInverse) * N;
    // Leaves and grass take light through themselves: bias them as if lit head-on.
    float biasNdotL = foliage ? 1.0 : NdotL;
    shadow = shadowLight(playerPos, playerNormal, biasNdotL, gl_FragCoord.xy, openSky);
#line 111 1
    // A face turned from the light is in its own shadow, whatever the map says.
    if (!foliage) {
        shadow *= smoothstep(-0.05, 0.05, NdotL);
    }

    vec3 direct = directIrradiance() * shadow;
    vec3 diffuse = direct * surfaceDiffuse(NdotL, mask);

    vec3 specular = vec3(0.0);
#line 121 1
    specular = direct * specularTerm(N, V, L, surfaceRoughness(mask, wet));
#line 123 1

    float ao = vertexAo;
#line 126 1
    ao *= ambientOcclusion(texcoord, enigmaLinearizeDepth(depth), interleavedGradientNoise(gl_FragCoord.xy));
#line 128 1

    // Block light comes from nearby sources, so occlusion dims it only half as much as sky light.
    vec3 ambient = (skyLight(skyLevel, skyAmbientColor()) + MIN_AMBIENT) * ao;
#line 132 1
    // Under water the sky's light arrives through the water and takes its colour.
    ambient *= submergedLightColor(playerPos);
#line 135 1
    ambient += blockLight(blockLevel) * mix(1.0, ao, 0.5);
    ambient = applyVisionEffects(ambient);

    vec3 color = albedo * (diffuse + ambient) + specular;
    color += albedo * emission * EMISSION_BRIGHTNESS;

#line 142 1
    color = mix(color, skyWithGlare(viewDir), distanceFogAmount(dist));
#line 144 1

    color = max(color, vec3(0.0));
    // Clouds between the camera and the geometry (seen from above the layer, or a peak inside
    // it); those behind the geometry are hidden by it.
    vec2 cloudDepth = vec2(1.0, 0.0);
#line 150 1
    color = applyClouds(color, enigmaSafeNormalize(playerPos), interleavedGradientNoise(gl_FragCoord.xy), dist, cloudDepth);
#line 152 1
    writeOutputs(color, cloudDepth);
}
