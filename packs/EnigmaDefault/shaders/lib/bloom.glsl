// bloom.glsl: colortex0's mip levels -> a 7-tile bloom atlas (composite4), and the atlas -> a bloom
// colour per pixel (composite5).
//
// Tile t (0..6) holds mip level t + 2 of colortex0 (1/4 down to 1/256 of the screen), blurred with a
// 7x7 binomial kernel (row 6 of Pascal's triangle, 1 6 15 20 15 6 1, over 64 per axis). Because a
// texel of level L already averages 2^L x 2^L screen pixels, the same 7-texel kernel blurs ever wider
// at each level, and the average of the seven tiles is a wide, smooth glow.
//
// Layout: tile 0 at the bottom-left corner, tiles 1..6 in a row to its right, each exactly the size
// of its mip level, so one atlas texel is one mip texel (no resampling), with BLOOM_PAD empty pixels
// around every tile so bilinear reads never bleed between tiles.
//
// Values are stored as pow(x / 128, 0.25): the fourth root spends the target's precision on the dim
// range where bloom is visible, and everything up to 128 fits in 0..1.

#include "/include/core.glsl"
#include "/include/settings.glsl"

const int BLOOM_TILES = 7;
const int BLOOM_FIRST_LOD = 2;
const float BLOOM_PAD = 2.0;
const float BLOOM_RANGE = 128.0;

float bloomEncode(float x) {
    return pow(clamp(x / BLOOM_RANGE, 0.0, 1.0), 0.25);
}

vec3 bloomEncode(vec3 x) {
    return pow(clamp(x / BLOOM_RANGE, 0.0, 1.0), vec3(0.25));
}

float bloomDecode(float e) {
    float e2 = e * e;
    return e2 * e2 * BLOOM_RANGE;
}

vec3 bloomDecode(vec3 e) {
    vec3 e2 = e * e;
    return e2 * e2 * BLOOM_RANGE;
}

// Size in texels of mip level `lod` of a `screen`-sized texture: GL halves and rounds down, never
// below one texel.
vec2 bloomMipSize(vec2 screen, int lod) {
    return max(floor(screen / exp2(float(lod))), vec2(1.0));
}

// Tile `tile` of the atlas as a pixel rectangle: xy = lower-left corner, zw = size.
vec4 bloomTileRect(int tile, vec2 screen) {
    vec2 size = bloomMipSize(screen, tile + BLOOM_FIRST_LOD);
    float x = BLOOM_PAD;
    for (int i = 0; i < tile; i++) {
        x += bloomMipSize(screen, i + BLOOM_FIRST_LOD).x + 2.0 * BLOOM_PAD;
    }
    return vec4(x, BLOOM_PAD, size);
}

// Binomial weight of tap `i` in -3..3: 1 6 15 20 15 6 1, over 64.
float bloomBinomial(int i) {
    int a = abs(i);
    return (a == 0 ? 20.0 : a == 1 ? 15.0 : a == 2 ? 6.0 : 1.0) / 64.0;
}

// The 7x7 binomial blur of level `lod` of `source` around texel `texel` (edges clamp).
vec3 bloomBlurLevel(sampler2D source, ivec2 texel, int lod, ivec2 size) {
    vec3 sum = vec3(0.0);
    for (int y = -3; y <= 3; y++) {
        float wy = bloomBinomial(y);
        for (int x = -3; x <= 3; x++) {
            ivec2 p = clamp(texel + ivec2(x, y), ivec2(0), size - 1);
            // Clamp before summing: one non-finite texel must not spread over the whole tile.
            vec3 c = clamp(texelFetch(source, p, lod).rgb, 0.0, BLOOM_RANGE);
            sum += c * (wy * bloomBinomial(x));
        }
    }
    return sum;
}

// composite4's work for one atlas pixel (`pixel` = gl_FragCoord.xy): the encoded blurred colour of
// the tile under it, alpha 1; (0, 0, 0, 0) in the padding.
vec4 bloomAtlasPixel(sampler2D source, vec2 pixel, vec2 screen) {
    for (int t = 0; t < BLOOM_TILES; t++) {
        vec4 rect = bloomTileRect(t, screen);
        vec2 local = pixel - rect.xy;
        if (all(greaterThanEqual(local, vec2(0.0))) && all(lessThan(local, rect.zw))) {
            int lod = t + BLOOM_FIRST_LOD;
            vec3 blurred = bloomBlurLevel(source, ivec2(local), lod, ivec2(rect.zw));
            return vec4(bloomEncode(blurred), 1.0);
        }
    }
    return vec4(0.0);
}

// Decoded tile `tile` at screen coordinate `uv` (0..1), bilinear inside the tile only.
vec3 bloomReadTile(sampler2D atlas, int tile, vec2 uv, vec2 screen) {
    vec4 rect = bloomTileRect(tile, screen);
    vec2 inside = clamp(uv * rect.zw, vec2(0.5), rect.zw - 0.5);
    return bloomDecode(texture(atlas, (rect.xy + inside) / screen).rgb);
}

// The bloom colour at `uv`: the seven tiles averaged with equal weight.
vec3 bloomGather(sampler2D atlas, vec2 uv, vec2 screen) {
    vec3 sum = vec3(0.0);
    for (int t = 0; t < BLOOM_TILES; t++) {
        sum += bloomReadTile(atlas, t, uv, screen);
    }
    return sum / float(BLOOM_TILES);
}

// How much bloom to mix in: BLOOM_STRENGTH, raised in the dark (`darkness` 0..1) by BLOOM_DARK_BOOST,
// so lights glow more at night and in caves than at noon.
float bloomAmount(float darkness) {
    return clamp(0.08 * BLOOM_STRENGTH * (1.0 + BLOOM_DARK_BOOST * clamp(darkness, 0.0, 1.0)), 0.0, 1.0);
}
