code: EP181
path: shaders/composite.fsh
line: 3
exit: 1
