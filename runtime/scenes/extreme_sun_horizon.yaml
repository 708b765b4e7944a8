# Stability at the extremes: sunrise with the sun on the horizon to within a thousandth of a degree
# (tick 23215: sun direction y = 1.2e-5), looking east into it: the light direction grazes every
# surface and the shadow map is edge-on.
name: extreme_sun_horizon
camera:
  position: [64.5, 74.0, 64.5]
  yaw: -90
  pitch: 2
  fov: 70
  near: 0.05
  far: 256
time_ticks: 23215
rain: 0.0
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
size: [320, 180]
