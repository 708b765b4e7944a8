#version 330 core
// Red = 1 where the depth with translucents (depthtex0) differs from the depth before them
// (depthtex1); green and blue keep both depths for diagnosis. texelFetch, not texture(): filtering
// would blend a pixel's depth with its neighbours' at silhouettes.
uniform sampler2D depthtex0;
uniform sampler2D depthtex1;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    float d0 = texelFetch(depthtex0, p, 0).r;
    float d1 = texelFetch(depthtex1, p, 0).r;
    out0 = vec4(abs(d0 - d1) > 0.0 ? 1.0 : 0.0, d0, d1, 1.0);
}
