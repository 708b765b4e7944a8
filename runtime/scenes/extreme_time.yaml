# Stability at the extremes: a very late time — worldDay 100,000,000 (worldTime still noon) and
# frameTimeCounter a moment before Iris wraps it at 3600 s, where animated patterns have the
# largest arguments.
name: extreme_time
camera:
  position: [64.5, 75.0, 30.5]
  yaw: 0
  pitch: 20
  fov: 70
  near: 0.05
  far: 256
time_ticks: 2400000006000
frame_time: 3599.9
rain: 0.0
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
size: [320, 180]
