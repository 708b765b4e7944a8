# Noon, looking down at the lake: screen-space reflections of the shore.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_noon_water
camera:
  position: [64.5, 74.0, 58.5]
  yaw: 0
  pitch: 28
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
