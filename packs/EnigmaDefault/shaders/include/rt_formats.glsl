// rt_formats.glsl: the render-target contract of EnigmaDefault, turned into const directives
// (formats and clear colours) plus the names every program uses for the G-buffer channels.
//
// The directives sit in a comment because their values (`RGBA16F`) are not GLSL; the build reads
// them line by line from any fragment source that includes this file, as Iris does.
//
// | target       | format  | clear     | content                                                   |
// |--------------|---------|-----------|-----------------------------------------------------------|
// | colortex0    | RGBA16F | fog       | HDR scene colour (linear, 1.0 = white lit by the noon sun)|
// | colortex1    | RGBA8   | 0,0,0,0   | albedo rgb (sRGB-encoded), a = 1 where opaque geometry    |
// | colortex2    | RGBA16F | 0,0,0,0   | view-space normal xyz, w = material mask (an integer)     |
// | colortex3    | RGBA8   | 0,0,0,0   | r block light, g sky light, b vertex AO, a emission       |
// | colortex4    | RGBA16F | 0,0,0,0   | bloom tile atlas (composite4)                             |
// | colortex5    | RGBA16F | 0,0,0,0   | water tint rgb, a = water mask (gbuffers_water)           |
// | colortex6    | RGBA16F | (none)    | lit opaque scene for reflections (deferred1)              |
// | colortex7    | RG16F   | (none)    | cloud depth: transmittance, distance (deferred1, clouds)  |
// | shadowcolor0 | RGBA8   | 1,1,1,1   | tint of light through translucent casters, with caustics  |
// | shadowcolor1 | RGBA8   | 1,1,1,1   | colour of light under water; a = caustic focus / 2        |
//
// shadowtex0 holds every caster, shadowtex1 only opaque ones. Both are plain `sampler2D` (no
// hardware filtering): lib/shadow.glsl compares depths itself, so any program may read them.

/*
const int colortex0Format = RGBA16F;
const int colortex1Format = RGBA8;
const int colortex2Format = RGBA16F;
const int colortex3Format = RGBA8;
const int colortex4Format = RGBA16F;
const int colortex5Format = RGBA16F;
const vec4 colortex1ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const vec4 colortex2ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const vec4 colortex3ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const vec4 colortex4ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const vec4 colortex5ClearColor = vec4(0.0, 0.0, 0.0, 0.0);
const int shadowcolor0Format = RGBA8;
const int shadowcolor1Format = RGBA8;
const vec4 shadowcolor0ClearColor = vec4(1.0, 1.0, 1.0, 1.0);
const vec4 shadowcolor1ClearColor = vec4(1.0, 1.0, 1.0, 1.0);
*/

// Material masks in colortex2.w (stored as the integer itself, not divided by 255).
const float MASK_SKY = 0.0;
const float MASK_TERRAIN = 1.0;
const float MASK_FOLIAGE = 2.0;
const float MASK_WATER = 3.0;
const float MASK_GLASS = 4.0;
const float MASK_EMISSIVE = 5.0;

// Read a mask back: RGBA16F holds small integers exactly, the rounding only guards filtering.
int decodeMask(float stored) {
    return int(stored + 0.5);
}
