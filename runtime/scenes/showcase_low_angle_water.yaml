# Just above the lake surface at noon: grazing-angle Fresnel and the mirrored sky.
# One of the seed's showcase shots (EnigmaDefault's golden images are rendered from these).
name: showcase_low_angle_water
camera:
  position: [64.5, 63.6, 66.5]
  yaw: 0
  pitch: 2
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
