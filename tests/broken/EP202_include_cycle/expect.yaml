code: EP202
path: shaders/lib/b.glsl
line: 2
exit: 1
