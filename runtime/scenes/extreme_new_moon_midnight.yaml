# Stability at the extremes: midnight at new moon (worldDay 4, moonPhase 4): the darkest sky the
# game has, so everything rests on the smallest light values.
name: extreme_new_moon_midnight
camera:
  position: [64.5, 78.0, 30.5]
  yaw: 0
  pitch: 10
  fov: 70
  near: 0.05
  far: 256
time_ticks: 114000
rain: 0.0
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
size: [320, 180]
