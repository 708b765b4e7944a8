code: EP241
path: shaders/shaders.properties
line: 2
exit: 1
