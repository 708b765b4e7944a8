# Rain at sunset, facing away from the sun: the rainbow around the anti-solar point.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_rain_sunset_rainbow
camera:
  position: [64.5, 80.0, 30.5]
  yaw: -90
  pitch: -6
  fov: 70
  near: 0.05
  far: 256
time_ticks: 11600
rain: 0.7
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
