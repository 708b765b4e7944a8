# The glass house's glowstone at night: bloom around emissive blocks.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_glow_night_bloom
camera:
  position: [79.5, 71.0, 40.5]
  yaw: 0
  pitch: 18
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
