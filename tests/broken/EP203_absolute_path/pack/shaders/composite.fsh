#version 330 core
#include "C:/Users/me/lib.glsl"
void main() {}
