#version 430 core
layout(local_size_x = 8, local_size_y = 4) in;
const vec2 workGroupsRender = vec2(1.0, 1.0);
layout(rgba8) uniform image2D colorimg2;
void main() {
    imageStore(colorimg2, ivec2(gl_GlobalInvocationID.xy), vec4(0.6, 0.0, 0.0, 1.0));
}
