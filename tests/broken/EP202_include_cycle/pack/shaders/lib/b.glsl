// b
#include "a.glsl"
