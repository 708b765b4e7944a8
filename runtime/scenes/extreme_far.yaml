# Stability at the extremes: extreme_origin's view with the whole world 30,000,000 blocks out (the
# world border): cameraPosition is ~3e7, which float32 resolves to 2 blocks, so a pack must work in
# camera-relative positions to look the same (the test allows a mean |ΔRGB| of 2).
name: extreme_far
camera:
  position: [64.5, 75.0, 30.5]
  yaw: 0
  pitch: 20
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
origin: [30000000, 0, 30000000]
