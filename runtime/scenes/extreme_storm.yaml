# Stability at the extremes: full rain with thunder at dusk over the lake: rain and wetness at 1,
# thunderStrength 1, clouds at full cover.
name: extreme_storm
camera:
  position: [64.5, 75.0, 30.5]
  yaw: 0
  pitch: 15
  fov: 70
  near: 0.05
  far: 256
time_ticks: 11500
rain: 1.0
thunder: 1.0
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
size: [320, 180]
