EP150:
  name: expression-syntax-error
  severity: error
  summary: A custom uniform or variable expression does not parse
  what: The value of a `uniform.<type>.<name>` or `variable.<type>.<name>` line is not a valid expression (a missing operand, an unbalanced parenthesis, a stray comma, two values without an operator between them, a single `&` or `|`).
  why: Iris drops a custom uniform whose expression does not parse, so every shader that reads it gets 0.
  example: uniform.float.fade = clamp(rainStrength * 2, 0, 1
  fix: Correct the expression at the column shown; the operators are `* / % + - == != < > <= >= && || ! -`.
EP151:
  name: invalid-number-literal
  severity: error
  summary: A number in an expression is malformed
  what: A token that starts with a digit or a dot is not a decimal number (`1.2.3`, `3x`, `0x10`), or its value is out of the float range.
  why: Iris cannot read the number and drops the whole custom uniform.
  example: uniform.float.scale = 1.2.5 * viewWidth
  fix: Write a decimal number such as `2`, `0.5`, `.5` or `1.0e3` (a trailing `f` is accepted).
EP152:
  name: unknown-expression-function
  severity: error
  summary: An expression calls a function that does not exist
  what: The name before `(` is not one of the functions of the custom uniform language (`sin`, `clamp`, `smooth`, `if`, `vec3`, …).
  why: Iris rejects the expression, so the custom uniform is not defined.
  example: uniform.float.x = saturate(rainStrength)
  fix: Use one of the listed functions; the message suggests the closest name.
EP153:
  name: wrong-argument-count
  severity: error
  summary: A function in an expression is called with the wrong number of arguments
  what: The call passes fewer or more arguments than the function accepts (`clamp` takes 3, `pow` takes 2, `if` takes an odd number of at least 3).
  why: No overload matches, so Iris drops the custom uniform.
  example: uniform.float.x = clamp(rainStrength, 1)
  fix: Pass the number of arguments the message lists.
EP154:
  name: unknown-expression-name
  severity: error
  summary: An expression refers to a name that is neither an Iris uniform nor a custom one
  what: An identifier in the expression is not a built-in uniform (`rainStrength`, `sunPosition`, …) and no `uniform.*`/`variable.*` of that name is defined.
  why: Iris reports "Unknown variable" and drops the custom uniform and everything that uses it. A common cause is a preprocessor macro (`PPT_RAIN`) that was not expanded.
  example: uniform.float.wet = rainStrenght * 0.5
  fix: Correct the spelling (the message suggests the closest name) or define the missing variable.
EP155:
  name: unknown-custom-uniform-type
  severity: warning
  summary: A custom uniform declares a type the language does not support
  what: The `<type>` part of `uniform.<type>.<name>` is not one of `bool float int vec2 vec3 vec4`.
  why: Iris ignores the line, so the uniform is never defined.
  example: uniform.mat4.myMatrix = gbufferModelView
  fix: Use one of `bool float int vec2 vec3 vec4`.
EP156:
  name: duplicate-custom-uniform
  severity: warning
  summary: A custom uniform or variable name is defined twice
  what: Two `uniform.*`/`variable.*` lines define the same name; the later one is ignored.
  why: Iris keeps the first definition, which is rarely what the author of the second one meant.
  example: |-
    uniform.float.fade = rainStrength
    uniform.float.fade = wetness
  fix: Rename one of the two or delete the one that should not be there.
EP157:
  name: custom-uniform-cycle
  severity: error
  summary: Custom uniforms depend on each other in a cycle
  what: Following the names used in the expressions leads from a custom uniform back to itself.
  why: Uniforms are evaluated in dependency order each frame; a cycle has no order, so none of its members can be computed.
  example: |-
    variable.float.a = b + 1
    variable.float.b = a * 2
  fix: Break the cycle, for example with `smooth(...)` of a built-in uniform instead of a self-reference.
EP158:
  name: expression-type-mismatch
  severity: error
  summary: An expression combines values of incompatible types
  what: An operator or function gets a vector where a scalar is needed (or vectors of different sizes), a matrix is used in arithmetic, or the result does not fit the declared type (a `vec3` uniform computed as a `float`).
  why: Iris type-checks the expression and drops it when no overload fits.
  example: uniform.vec3.sun = sunPosition.y
  fix: Use a component (`v.x`), build a vector with `vec3(...)`, or change the declared type.
EP159:
  name: unknown-field
  severity: error
  summary: A `.field` access names no component of the value
  what: The field after `.` is not a component of the value (`x y z w`, `r g b a`, `s t p q` or `0`–`3`, within the vector's size), or the value is a scalar.
  why: Iris resolves fields to component accessors; an unknown one makes the expression invalid.
  example: uniform.float.h = cameraPosition.w
  fix: Use a component that exists; on a matrix, `.0`–`.3` select a column.
EP160:
  name: invalid-custom-uniform-name
  severity: warning
  summary: A custom uniform key has no valid name
  what: The key is `uniform.<type>` without a name, or the name is not a GLSL identifier (letters, digits and `_`, not starting with a digit).
  why: The uniform could never be declared in GLSL under that name.
  example: uniform.float.my-fade = rainStrength
  fix: Write the key as `uniform.<type>.<identifier>`.
EP161:
  name: custom-uniform-shadows-builtin
  severity: warning
  summary: A custom uniform reuses the name of a built-in Iris uniform
  what: The name of a `uniform.*`/`variable.*` line is already a uniform that Iris provides (`rainStrength`, `frameTime`, …).
  why: Iris refuses custom uniforms that shadow built-in ones and keeps loading the pack, so the definition is dropped and every use of the name (its own expression included) reads the built-in value.
  example: uniform.float.rainStrength = wetness
  fix: Pick a new name and use it in the shaders.
EP162:
  name: uses-broken-custom-uniform
  severity: warning
  summary: A custom uniform is dropped because one it uses has errors
  what: The expression refers to a custom uniform or variable whose own definition was rejected (see the diagnostic at that definition).
  why: Iris drops every custom uniform that depends on a broken one.
  example: |-
    variable.float.a = sin(             # broken
    uniform.float.b = a * 2             # dropped with it
  fix: Fix the definition named in the message.
EP163:
  name: enabled-expression-syntax-error
  severity: warning
  summary: A `program.<name>.enabled` expression does not parse, so the program stays enabled
  what: The value is not a boolean expression of option names and `true 1 false 0` joined by `!`, `&&`, `||` and parentheses.
  why: Iris treats an unreadable expression as true; the program runs although the author probably meant a condition.
  example: program.composite2.enabled = BLOOM &&
  fix: Correct the expression at the column shown.
EP164:
  name: enabled-unknown-option
  severity: warning
  summary: A `program.<name>.enabled` expression names an unknown option, which counts as true
  what: A word in the expression is neither `true 1 false 0` nor a boolean option of the pack.
  why: Iris evaluates unknown names as true, so a misspelt option silently keeps the program enabled.
  example: program.composite2.enabled = BLOM
  fix: Correct the option name (the message suggests the closest one) or define the option.
