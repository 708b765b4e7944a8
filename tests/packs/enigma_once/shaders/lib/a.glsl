#include "common.glsl"
float a() { return half_(); }
