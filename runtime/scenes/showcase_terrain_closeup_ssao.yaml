# Close-up of the hillside by the cave: ambient occlusion in creases and corners.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_terrain_closeup_ssao
camera:
  position: [46.5, 79.0, 31.5]
  yaw: 20
  pitch: 35
  fov: 70
  near: 0.05
  far: 256
time_ticks: 6000
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
