code: EP203
path: shaders/composite.fsh
line: 2
exit: 1
