// level 2

#include "/lib/missing.glsl"
