"""GLSL text transforms that keep every line where it was: the one source preparation and its steps."""
