// shared header without an include guard
#define COMMON_SCALE 2.0
