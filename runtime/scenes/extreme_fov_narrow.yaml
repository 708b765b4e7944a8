# Stability at the extremes: a 10° field of view (a spyglass): projection terms 8× the usual,
# screen-space effects stretched over few blocks.
name: extreme_fov_narrow
camera:
  position: [64.5, 75.0, 30.5]
  yaw: 0
  pitch: 8
  fov: 10
  near: 0.05
  far: 256
time_ticks: 6000
rain: 0.0
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
size: [320, 180]
