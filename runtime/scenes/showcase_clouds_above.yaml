# Above the cloud layer at noon, looking down at the clouds.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_clouds_above
camera:
  position: [64.5, 215.0, 40.5]
  yaw: 0
  pitch: 30
  fov: 70
  near: 0.05
  far: 320
time_ticks: 6000
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
