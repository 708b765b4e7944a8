# Properties syntax and preprocessing (EP120–EP129 band shared with the C-like preprocessor, EP190–EP199).
EP121:
  name: properties-syntax
  severity: error
  summary: A properties line cannot be read
  what: A line of a Java-properties file has a malformed `\uXXXX` escape (fewer than four hexadecimal digits) or is otherwise unreadable.
  why: Java's `Properties.load`, which Iris uses, throws on such a line and the whole file is lost; enigma-pack drops only that entry.
  example: |
    screen.title=Caf\u00e
  fix: Write exactly four hexadecimal digits after `\u` (`\u00e9`), or `\\u` for a literal backslash.
EP122:
  name: spaced-hash-directive
  severity: warning
  summary: A `# define`-style line in a properties file is a comment
  what: A properties line starts with `#`, a space, and then a preprocessor directive such as `define`, `ifdef` or `endif`.
  why: Iris keeps a `#` line as a directive only when the directive word follows `#` immediately; with a space the whole line is a comment and the intended conditional or define silently does nothing.
  example: |
    # ifdef BLOOM
    program.composite1.enabled=true
    # endif
  fix: Remove the space after `#` (`#ifdef BLOOM`), or reword the comment.
EP123:
  name: hash-in-property-line
  severity: warning
  summary: A `#` inside a property line is deleted, not a comment
  what: A properties line that is not a comment or directive contains `#`.
  why: Iris's properties preprocessor deletes every `#` from such lines, so a trailing `# comment` becomes part of the value (`value comment`).
  example: |
    shadowMapResolution=2048 # higher is sharper
  fix: Put the comment on its own line starting with `#`.
EP125:
  name: malformed-define
  severity: error
  summary: A `#define` cannot be parsed
  what: The macro name is missing or not an identifier, the parameter list is malformed or repeats a name, or `##` starts or ends the body.
  why: The macro is not defined, so every later use of it reads differently than intended, and the GLSL compiler rejects the line.
  example: |
    #define 2X 1
    #define MIX(a, a) a
  fix: Write `#define NAME value` or `#define NAME(a, b) value` with distinct parameter names.
EP126:
  name: macro-redefined
  severity: warning
  summary: A macro is redefined with a different value
  what: A `#define` gives an already defined macro a different body or parameter list without an `#undef` first.
  why: C and most GLSL compilers reject or warn about incompatible redefinitions; the later value wins, which often hides a mistake.
  example: |
    #define SHADOW_RES 1024
    #define SHADOW_RES 2048
  fix: Add `#undef NAME` before the second definition, or remove one of them.
EP127:
  name: reserved-macro-name
  severity: warning
  summary: A reserved name is defined or undefined
  what: A `#define` or `#undef` names `defined`, a GLSL predefined macro (`__LINE__`, `__FILE__`, `__VERSION__`) or a name starting with `GL_`.
  why: GLSL reserves these names; drivers reject them or behave unpredictably.
  example: |
    #define GL_FANCY 1
  fix: Pick another name.
EP128:
  name: unknown-directive
  severity: warning
  summary: An unknown preprocessor directive is dropped
  what: A line starts with `#` followed by a word that is not a directive the preprocessor knows (in properties files a `#` line counts as a directive when it starts with a directive word, so `#iffy` or `#defines` land here).
  why: The line has no effect; usually it is a typo of a real directive or a comment missing a space.
  example: |
    #ifdeff BLOOM
  fix: Correct the directive word, or make the line a comment.
EP129:
  name: extra-directive-tokens
  severity: warning
  summary: Text after a directive is ignored
  what: '`#else`, `#endif`, `#ifdef NAME`, `#ifndef NAME` or `#undef NAME` is followed by more text.'
  why: The extra text has no effect, which is rarely what was meant (`#ifdef A B` tests only `A`).
  example: |
    #endif BLOOM
  fix: Remove the text or turn it into a `//` comment.
EP130:
  name: line-directive-dropped
  severity: warning
  summary: A `#line` directive is dropped
  what: The source contains a `#line` directive.
  why: enigma-pack numbers the flattened program itself and maps driver messages back through its source map; a hand-written `#line` would break that mapping.
  example: |
    #line 10
  fix: Remove the `#line` directive.
EP131:
  name: include-unavailable
  severity: warning
  summary: An `#include` cannot be followed here
  what: An `#include` appears where no include handler is available (for example in a properties file).
  why: The included text is not inserted; Iris fails the same include.
  example: |
    #include "common.properties"
  fix: Copy the shared lines into the file.
EP132:
  name: include-too-deep
  severity: error
  summary: Includes are nested too deeply
  what: Includes nest more than 100 levels deep.
  why: Such depth only happens with an include cycle the include resolver did not catch, or generated input; preprocessing stops descending.
  example: |
    // a.glsl
    #include "a.glsl"
  fix: Break the include cycle.
EP133:
  name: macro-expansion-limit
  severity: error
  summary: Macro expansion exceeds a limit
  what: Expanding a line nested macros deeper than the depth limit (64) or produced too many tokens (100 000 per line, or 8 per source token on long lines; 5 000 000 per file).
  why: Runaway or exponential macros would hang the build; the line is kept unexpanded and the macro is not expanded again.
  example: |
    #define A x x
    #define B A A
    #define C B B
    // … twenty more levels
  fix: Rewrite the macro so it does not grow exponentially.
EP134:
  name: macro-argument-count
  severity: error
  summary: A function-like macro is called with the wrong number of arguments
  what: The number of comma-separated arguments in a macro call differs from the number of parameters in its `#define`.
  why: The GLSL compiler rejects the call; enigma-pack leaves it unexpanded.
  example: |
    #define MIX(a, b) ((a) + (b))
    float x = MIX(1.0);
  fix: Pass one argument per parameter.
EP135:
  name: define-missing-whitespace
  severity: warning
  summary: No space between a macro name and its value
  what: A `#define` name is followed directly by a character that is neither a space nor `(`.
  why: C requires a space here; compilers accept it with a warning, and the result is easy to misread as a function-like macro.
  example: |
    #define X+1
  fix: Put a space after the macro name.
EP136:
  name: multiple-version
  severity: warning
  summary: More than one active `#version` line
  what: After conditionals are resolved, a program has several active `#version` lines.
  why: All active `#version` lines are hoisted to the top of the program (as Iris does); GLSL allows only one, so the driver rejects the program.
  example: |
    #version 330
    #include "lib/common.glsl"   // also says #version 330
  fix: Keep one `#version` line per program, in the program file itself.
EP137:
  name: directive-syntax
  severity: error
  summary: A directive is missing its operand
  what: '`#ifdef`, `#ifndef` or `#undef` lacks a valid macro name, or `#include` lacks a file name.'
  why: The directive cannot do anything; a conditional with a bad name is taken as false.
  example: |
    #ifdef
    #include ""
  fix: Add the macro name or file name.
EP138:
  name: unterminated-comment
  severity: warning
  summary: A block comment is never closed
  what: A `/*` has no matching `*/` before the end of the file.
  why: Everything after it is a comment, including directives; the GLSL compiler rejects an unterminated comment.
  example: |
    /* tuning values
    #define SSAO 1
  fix: Close the comment with `*/`.
EP190:
  name: error-directive
  severity: error
  summary: An active `#error` directive was reached
  what: Preprocessing reached an `#error` line in active code; its text is the message.
  why: Pack authors use `#error` to reject unsupported option combinations; the GLSL compiler fails there too.
  example: |
    #if SHADOW_RES > 8192
    #error "shadow map too large"
    #endif
  fix: Change the option values so the `#error` branch is inactive.
EP191:
  name: if-expression-syntax
  severity: error
  summary: An `#if` or `#elif` expression is invalid
  what: The expression (after macro expansion) is empty, has a syntax error, an invalid or too large literal, or is nested too deeply.
  why: The condition cannot be evaluated; enigma-pack takes it as false.
  example: |
    #if SHADOWS &&
  fix: Write a complete C integer expression.
EP192:
  name: if-division-by-zero
  severity: error
  summary: Division by zero in an `#if` expression
  what: An evaluated `/` or `%` in an `#if`/`#elif` expression has a zero right operand.
  why: The value is undefined; enigma-pack takes the condition as false.
  example: |
    #define STEPS 0
    #if 64 / STEPS > 4
  fix: Guard the division (`STEPS > 0 && 64 / STEPS > 4`).
EP193:
  name: conditional-without-if
  severity: warning
  summary: '`#elif`, `#else` or `#endif` without a matching `#if`'
  what: A conditional directive appears where no `#if`, `#ifdef` or `#ifndef` is open. In a program the count spans includes, so an included file's `#endif` that closes an `#if` of the file including it is not this problem; this is a closer with nothing to close anywhere in the program, or in the properties file.
  why: Iris ignores such a directive and goes on, and enigma-pack does the same, so the pack builds; but the lines around it are probably not in the branch that was intended, and a stricter preprocessor or a later edit that adds the missing `#if` changes what is compiled.
  example: |
    // shaders/lib/common.glsl, included by programs that open no conditional before it
    float luma(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }
    #endif
  fix: Remove the stray directive, or add the `#if` it was meant to close.
EP194:
  name: unterminated-conditional
  severity: warning
  summary: An `#if` is never closed
  what: The input ends while an `#if`, `#ifdef` or `#ifndef` is still open. For a program the input is the whole program with its includes spliced in (a conditional may close in another file); for a properties file (`shaders.properties`, `block.properties`, `item.properties`, `entity.properties`, …) it is that file.
  why: Iris's preprocessors close an open conditional at the end of input, as if `#endif` were the last line, so the lines of the branch that was being taken are kept and the others dropped; enigma-pack gives the same outcome and the pack builds. A missing `#endif` is still usually a mistake, and a real C preprocessor rejects it.
  example: |
    # block.properties
    #if MC_VERSION >= 11300
    block.10=minecraft:grass_block
    #else
    block.10=minecraft:grass
  fix: Add the missing `#endif` where the conditional should end.
EP195:
  name: conditional-after-else
  severity: error
  summary: '`#elif` or `#else` after `#else`'
  what: A conditional has another branch after its `#else`.
  why: C does not allow it; enigma-pack treats that branch as inactive.
  example: |
    #ifdef A
    #else
    #elif B
    #endif
  fix: Move the `#elif` before the `#else`, or remove the duplicate `#else`.
EP196:
  name: float-in-if
  severity: warning
  summary: A floating-point value in an `#if` expression
  what: An `#if`/`#elif` expression contains a floating-point number (often from a macro such as `MC_RENDER_QUALITY`, defined as `1.0`).
  why: C preprocessors (including the one Iris uses) reject floats in `#if`; enigma-pack compares them as floats, so its result may differ from Iris's.
  example: |
    #if MC_RENDER_QUALITY > 0.5
  fix: Compare integers, for example an option with values `50 100`.
EP197:
  name: warning-directive
  severity: warning
  summary: An active `#warning` directive was reached
  what: Preprocessing reached a `#warning` line in active code; its text is the message.
  why: Pack authors use `#warning` to flag questionable option combinations.
  example: |
    #warning "SSAO is slow at this resolution"
  fix: Change the option values, or remove the `#warning`.
EP198:
  name: if-shift-range
  severity: warning
  summary: A shift count outside 0–63 in an `#if` expression
  what: An evaluated `<<` or `>>` in an `#if` expression shifts by a negative count or by 64 bits or more.
  why: The result is undefined in C; enigma-pack uses 0 (or -1 for a negative value shifted right).
  example: |
    #if (1 << 64) > 0
  fix: Shift by 0 to 63 bits.
EP199:
  name: if-trailing-tokens
  severity: warning
  summary: Text after a complete `#if` expression is ignored
  what: An `#if`/`#elif` expression is complete before the end of its line, and what follows cannot continue it (a typo such as `!defied(X)`, where the undefined `defied` ends the expression and `(X) …` is left over, or a single `=`).
  why: Iris's preprocessor (JCPP) evaluates the expression up to that point and only warns about the rest ("Unexpected nonwhite token"), so the pack loads in the game; enigma-pack takes the same value, so the build matches, but the condition is almost certainly not the one the author meant.
  example: |
    #if !defined(BLUR_WATER) && !defied(BLUR_DOF)
  fix: Correct the expression (here `defined`), so that every part of it counts.
