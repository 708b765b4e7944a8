# Midnight over the meadow and the lake, lit by the moon.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_night_moonlight
camera:
  position: [64.5, 84.0, 24.5]
  yaw: 0
  pitch: 14
  fov: 70
  near: 0.05
  far: 256
time_ticks: 18000
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
