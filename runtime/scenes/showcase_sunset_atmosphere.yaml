# Sunset looking west: the warm horizon and the atmosphere's gradient.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_sunset_atmosphere
camera:
  position: [64.5, 84.0, 24.5]
  yaw: 90
  pitch: -4
  fov: 70
  near: 0.05
  far: 256
time_ticks: 12400
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
