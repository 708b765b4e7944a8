# Stability at the extremes: the reference view for extreme_far. Noon over the lake with terrain,
# water (waves, caustics) and clouds in view, the world at its usual place (origin 0, 0, 0).
name: extreme_origin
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
