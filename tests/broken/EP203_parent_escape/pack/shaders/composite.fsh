#version 330 core

#include "../../outside.glsl"
void main() {}
