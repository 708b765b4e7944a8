# Under the lake at noon, looking up at the surface (and the ice sheet) from below.
name: underwater
camera:
  position: [66.5, 57.5, 86.5]
  yaw: 150
  pitch: -22
time_ticks: 6000
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
