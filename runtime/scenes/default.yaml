# The default scene: a morning view south over the meadow, the lake (with its ice sheet), the glass
# house (east, left) and the cave hill (west, right). World coordinates are blocks: +X east, +Y up,
# +Z south; yaw 0 looks south, pitch > 0 looks down (the game's F3 convention).
name: default
camera:
  position: [64.5, 84.0, 24.5]
  yaw: 0
  pitch: 14
  fov: 70
  near: 0.05
  far: 256
time_ticks: 3500
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
