# Stability at the extremes: the camera inside solid ground (dirt, 5 blocks under the grass at
# 64, 40): back faces, depth 0 at the eye, no sky light.
name: extreme_inside_block
camera:
  position: [64.5, 61.5, 40.5]
  yaw: 30
  pitch: 10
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
