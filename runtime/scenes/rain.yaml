# A rainy afternoon at the foot of the hill, looking west into the torch-lit cave mouth.
name: rain
camera:
  position: [68.5, 79.0, 43.5]
  look_at: [48.5, 75.0, 38.5]
time_ticks: 8000
rain: 1.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
