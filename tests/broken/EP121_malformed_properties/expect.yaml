code: EP121
path: shaders/shaders.properties
line: 3
exit: 1
