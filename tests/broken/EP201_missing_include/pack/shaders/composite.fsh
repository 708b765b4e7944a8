#version 330 core
#include "/lib/a.glsl"
void main() {}
