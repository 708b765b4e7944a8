code: EP171
path: shaders/composite.fsh
line: 2
exit: 1
