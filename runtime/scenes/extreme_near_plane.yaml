# Stability at the extremes: looking straight down at a grass block whose top face lies exactly on
# the near plane (0.05 blocks below the eye): depth at its smallest, the view vector vertical.
name: extreme_near_plane
camera:
  position: [64.5, 67.05, 40.5]
  yaw: 0
  pitch: 90
  fov: 70
  near: 0.05
  far: 256
time_ticks: 6000
rain: 0.0
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
size: [320, 180]
