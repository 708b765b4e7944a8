#version 430 core
// colortex3 is only ever used as an image (as Rethinking Voxels' integer depth buffer is):
// no pass samples it, yet the target must exist for every image pass to share it.
layout(local_size_x = 8, local_size_y = 8) in;
const vec2 workGroupsRender = vec2(1.0, 1.0);
layout(r32ui) uniform uimage2D colorimg3;
void main() {
    imageStore(colorimg3, ivec2(gl_GlobalInvocationID.xy), uvec4(100u));
}
