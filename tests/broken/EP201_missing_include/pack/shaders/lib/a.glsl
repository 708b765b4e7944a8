// level 1
#include "b.glsl"
