# Golden hour, looking towards the low sun: sky glare around the sun.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_golden_hour_glare
camera:
  position: [64.5, 84.0, 24.5]
  yaw: 90
  pitch: -10
  fov: 70
  near: 0.05
  far: 256
time_ticks: 11000
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
