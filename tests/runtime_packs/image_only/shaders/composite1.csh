#version 430 core
layout(local_size_x = 8, local_size_y = 8) in;
const vec2 workGroupsRender = vec2(1.0, 1.0);
layout(r32ui) uniform uimage2D colorimg3;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if ((p.x & 1) == 0) imageAtomicMax(colorimg3, p, 150u);
}
