#version 330 core
#line 1 0
#define ENIGMA 1
#define ENIGMA_STAGE_VERTEX 1
#define PPT_NONE 0
#define PPT_RAIN 1
#define PPT_SNOW 2
#line 2 1
// shadow_solid (vertex): opaque casters into the distorted shadow map. Only the position matters:
// an opaque block blocks all light, so shadow_solid.fsh needs no texture, tint or material.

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

#line 207 3
#define ENIGMA_HAS_VERTEX_INPUTS
layout(location = 0) in vec3 vaPosition;       // model space; chunk geometry adds `chunkOffset`
layout(location = 1) in vec4 vaColor;          // tint x ambient occlusion, 0..1
layout(location = 2) in vec2 vaUV0;            // texture coordinate in `gtexture` (atlas), 0..1
layout(location = 4) in ivec2 vaUV2;           // block, sky light in 1/16 steps: level * 16, 0..240
layout(location = 5) in vec3 vaNormal;         // unit model-space normal
layout(location = 11) in vec4 mc_Entity;       // x = block ID from block.properties (-1 unmapped)
layout(location = 12) in vec2 mc_midTexCoord;  // atlas coordinate of the quad's centre
layout(location = 13) in vec4 at_tangent;      // xyz model-space tangent, w = bitangent sign
layout(location = 14) in vec4 at_midBlock;     // xyz = offset to block centre x 64, w = emission 0..15
#line 218 3

// ------------------------------------------------------------------------------------------------
// Samplers (opt-in). Define ENIGMA_USE_<NAME> before including, e.g. ENIGMA_USE_COLORTEX3.
// With ENIGMA_SHADOW_HARDWARE_FILTERING the shadow depth textures become comparison samplers
// (pair it with `const bool shadowHardwareFiltering = true;`).
// ------------------------------------------------------------------------------------------------

#line 240 3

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

#line 415 3

// Model-space position of the current vertex, chunk offset applied.
vec3 enigmaModelPosition() {
    return vaPosition + chunkOffset;
}

vec3 enigmaViewPosition() {
    return (modelViewMatrix * vec4(enigmaModelPosition(), 1.0)).xyz;
}

// The clip position every geometry pass writes to gl_Position (shadow pass included).
vec4 enigmaClipPosition() {
    return projectionMatrix * (modelViewMatrix * vec4(enigmaModelPosition(), 1.0));
}

vec3 enigmaViewNormal() {
    return enigmaSafeNormalize(normalMatrix * vaNormal);
}

// Texture coordinate in `gtexture`, `textureMatrix` applied.
vec2 enigmaTexCoord() {
    return (textureMatrix * vec4(vaUV0, 0.0, 1.0)).xy;
}

// Lightmap coordinate (x = block, y = sky), at texel centres of a 16x16 lightmap: (0.5..15.5) / 16.
vec2 enigmaLightmapCoord() {
    return vec2(vaUV2) * ENIGMA_LIGHTMAP_SCALE + ENIGMA_LIGHTMAP_OFFSET;
}

// Fullscreen passes draw one triangle whose `vaPosition.xy` (and `vaUV0`) are screen coordinates in
// 0..1 units: (0,0), (2,0), (0,2), as Iris's fullscreen quad uses 0..1.
vec4 enigmaFullscreenPosition() {
    return vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0);
}

#line 451 3

// ------------------------------------------------------------------------------------------------
// Fragment helpers
// ------------------------------------------------------------------------------------------------

#line 464 3

#line 1 5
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

#line 1 6
// common.glsl: small shared utilities, turning block IDs into material classes and sRGB texels
// into linear colour, plus the power and luma helpers every other library uses.
//
// Depends on /include/core.glsl (constants, `enigmaLuma`) and /include/rt_formats.glsl (masks).

#line 1 7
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
#line 1 8
// noise.glsl: procedural noise, turning pixel or world coordinates into repeatable pseudo-random
// values: interleaved gradient noise for dithering sample patterns, integer hashes, value noise
// and Vogel-disc points. (The caustics and the cloud cover come from a texture: lib/cloudWater.glsl.)
//
// Everything is computed, nothing is read from `noisetex`, so the results do not depend on the
// noise texture's size or filtering.

#line 9 8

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
#line 20 5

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

#line 8 1

void main() {
    vec4 clip = enigmaClipPosition();
    gl_Position = vec4(distortShadowClip(clip.xyz / clip.w), 1.0);
}
