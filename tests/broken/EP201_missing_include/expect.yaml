code: EP201
path: shaders/lib/b.glsl
line: 3
exit: 1
