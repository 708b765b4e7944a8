#include "common.glsl"
float b() { return half_(); }
