# Sunrise from the top of the hill, looking east into the sun: light shafts through the trees.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_sunrise_mountain
camera:
  position: [37.5, 90.0, 46.5]
  yaw: -90
  pitch: 8
  fov: 70
  near: 0.05
  far: 256
time_ticks: 300
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
