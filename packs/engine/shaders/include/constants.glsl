// constants.glsl: math and world constants shared by the engine library.
//
// Has no dependencies, so any file may include it on its own; core.glsl includes it first.
// Values are `const float` rather than macros so they obey GLSL scoping and show up in compiler
// messages by name.

#ifndef ENIGMA_CONSTANTS_GLSL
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

#endif  // ENIGMA_CONSTANTS_GLSL
