# Stability at the extremes: a 150° field of view: the frustum edges at 75° off axis, projection
# terms near their limit, the sky and fog seen almost sideways.
name: extreme_fov_wide
camera:
  position: [64.5, 75.0, 30.5]
  yaw: 0
  pitch: 15
  fov: 150
  near: 0.05
  far: 256
time_ticks: 6000
rain: 0.0
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
size: [320, 180]
