# Under the lake in the morning, looking up: coloured light shafts through the water.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_underwater_shafts
camera:
  position: [60.5, 57.5, 84.5]
  yaw: 200
  pitch: -35
  fov: 70
  near: 0.05
  far: 256
time_ticks: 4000
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
