# defaults.yaml: render-target and pack-directive defaults (the seed's RenderTargetConfig defaults).
#
# A pack's const directives (`const int colortex2Format = RGBA16F;`, `const float shadowDistance = 96.0;`,
# ...) override these values key by key; whatever a pack leaves unset comes from here. The values are
# Iris's defaults (its const directives and render-target defaults), except that unsized `RGBA` is spelled `RGBA8`.
#
# Each section is keyed by target index (colortex 0..15, depthtex 0..2, shadowtex 0..1, shadowcolor 0..7).
# Keys of a colour target: format (an internal format name), clear (cleared every frame), clear_color
# ([r, g, b, a] in 0..1, or `fog`: the fog colour with alpha 1), mipmaps (colortexNMipmapEnabled).
# Keys of a depth target: format, clear, clear_depth; shadowtexN also mipmaps and nearest
# (shadowtexNMipmap, shadowtexNNearest). shadowcolorN: format, clear, clear_color, mipmaps, nearest.

schema: 1

colortex:
  0: {format: RGBA8, clear: true, clear_color: fog, mipmaps: false}
  1: {format: RGBA8, clear: true, clear_color: [1.0, 1.0, 1.0, 1.0], mipmaps: false}
  2: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  3: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  4: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  5: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  6: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  7: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  8: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  9: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  10: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  11: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  12: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  13: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  14: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}
  15: {format: RGBA8, clear: true, clear_color: [0.0, 0.0, 0.0, 0.0], mipmaps: false}

# depthtex0 is the live depth buffer; depthtex1 is copied before translucents, depthtex2 before the hand.
depthtex:
  0: {format: DEPTH_COMPONENT24, clear: true, clear_depth: 1.0}
  1: {format: DEPTH_COMPONENT24, clear: true, clear_depth: 1.0}
  2: {format: DEPTH_COMPONENT24, clear: true, clear_depth: 1.0}

# shadowtex0 holds every shadow caster, shadowtex1 only the opaque ones.
shadowtex:
  0: {format: DEPTH_COMPONENT24, clear: true, clear_depth: 1.0, mipmaps: false, nearest: false}
  1: {format: DEPTH_COMPONENT24, clear: true, clear_depth: 1.0, mipmaps: false, nearest: false}

shadowcolor:
  0: {format: RGBA8, clear: true, clear_color: [1.0, 1.0, 1.0, 1.0], mipmaps: false, nearest: false}
  1: {format: RGBA8, clear: true, clear_color: [1.0, 1.0, 1.0, 1.0], mipmaps: false, nearest: false}
  2: {format: RGBA8, clear: true, clear_color: [1.0, 1.0, 1.0, 1.0], mipmaps: false, nearest: false}
  3: {format: RGBA8, clear: true, clear_color: [1.0, 1.0, 1.0, 1.0], mipmaps: false, nearest: false}
  4: {format: RGBA8, clear: true, clear_color: [1.0, 1.0, 1.0, 1.0], mipmaps: false, nearest: false}
  5: {format: RGBA8, clear: true, clear_color: [1.0, 1.0, 1.0, 1.0], mipmaps: false, nearest: false}
  6: {format: RGBA8, clear: true, clear_color: [1.0, 1.0, 1.0, 1.0], mipmaps: false, nearest: false}
  7: {format: RGBA8, clear: true, clear_color: [1.0, 1.0, 1.0, 1.0], mipmaps: false, nearest: false}

# Shadow map directives: shadowMapResolution, shadowDistance, shadowNearPlane, shadowFarPlane,
# shadowDistanceRenderMul, shadowIntervalSize, shadowMapFov, shadowHardwareFiltering.
# Keys are the Iris const-directive names, so a pack's directives override them one to one.
shadow:
  shadowMapResolution: 1024           # texels per side (square)
  shadowDistance: 160.0            # blocks covered by the orthographic shadow projection
  shadowNearPlane: 0.05
  shadowFarPlane: 256.0
  shadowDistanceRenderMul: -1.0    # negative: not set by the pack
  shadowIntervalSize: 2.0          # blocks the shadow camera snaps to, against shimmering
  shadowMapFov: null                  # null: orthographic; a number: perspective field of view in degrees
  shadowHardwareFiltering: false   # true: shadowtex0/1 are comparison samplers

# Pack directives.
pack:
  noiseTextureResolution: 256   # size of the generated `noisetex`
  sunPathRotation: 0.0          # degrees the sun path is tilted
  ambientOcclusionLevel: 1.0    # vanilla ambient occlusion strength, clamped to 0..1
  wetnessHalflife: 600.0        # half-life of `wetness` rising towards rainStrength
  drynessHalflife: 200.0        # half-life of `wetness` falling back
  eyeBrightnessHalflife: 10.0   # half-life of `eyeBrightnessSmooth`
  centerDepthHalflife: 1.0      # half-life of `centerDepthSmooth`
