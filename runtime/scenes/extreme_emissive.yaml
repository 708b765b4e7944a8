# Stability at the extremes: the glass house's glowstone at night with block light a million times
# brighter (`options:` builds the pack with BLOCK_LIGHT_STRENGTH = 1e6 for this scene): emission far
# past half-float range (65504) in the RGBA16F scene target, through bloom and the tonemap.
name: extreme_emissive
camera:
  position: [79.5, 71.0, 40.5]
  yaw: 0
  pitch: 18
  fov: 70
  near: 0.05
  far: 256
time_ticks: 18000
rain: 0.0
options:
  BLOCK_LIGHT_STRENGTH: 1000000.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
