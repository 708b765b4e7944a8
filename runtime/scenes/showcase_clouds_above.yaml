# Above the cloud layer at noon, looking down across the cloud tops to the horizon: bright tops,
# self-shadowed sides, the terrain showing through the gaps. The layer is lowered to y 140 so the
# 128-block world stays in view below it.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_clouds_above
camera:
  position: [64.5, 215.0, -40.5]
  yaw: 0
  pitch: 32
  fov: 70
  near: 0.05
  far: 400
time_ticks: 6000
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
  cloud_height: 140
