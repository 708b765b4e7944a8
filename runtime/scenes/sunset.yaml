# Sunset over the lake: from the east shore looking west across the water towards the hill, the sun
# a few degrees above the horizon.
name: sunset
camera:
  position: [92.5, 70.0, 80.5]
  yaw: 90
  pitch: 4
time_ticks: 12300
rain: 0.0
size: [320, 180]
world:
  seed: 1
  size_chunks: 8
  sea_level: 62
