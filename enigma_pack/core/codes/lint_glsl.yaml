EP310:
  name: reserved-word-identifier
  severity: warning
  summary: A word reserved for future use names a variable, function, parameter, member or type
  what: A declaration uses one of the words the GLSL specification reserves for future use in every version (`input`, `output`, `filter`, `common`, `partition`, `active`, `class`, `union`, `enum`, `template`, `static`, `inline`, `long`, `short`, `half`, `fixed`, `unsigned`, `sizeof`, `cast`, `namespace`, `using`, …) as its name.
  why: Conforming compilers (Mesa, AMD, glslang) reject the program with a syntax error, while NVIDIA accepts several of these words, so the pack works on one machine and fails on the next.
  example: |
    vec4 output = texture(colortex0, uv);   // `output` is reserved
  fix: Rename the declaration and its uses (`outputColor`), or `#define output outputColor` in a shared header.
EP311:
  name: version-keyword-identifier
  severity: warning
  summary: A word that is a keyword in other GLSL versions names something
  what: A declaration is named with a word that later GLSL versions made a keyword (`sample`, `patch`, `precise`, `subroutine` from 4.00; `buffer`, `shared` from 4.30; `coherent`, `readonly`, `writeonly`, `restrict`, `volatile` from 4.20; `layout` from 1.40; `flat`, `smooth`, `uint`, `case` from 1.30; …), or `packed`, which versions before 1.40 reserve. The program's own `#version` allows the name, or the version is unknown.
  why: >-
    Some drivers reserve newer keywords whatever the `#version` (AMD reports
    `Syntax error: "sample" parse error` for a pack's `sample` variable), and raising the `#version`
    later breaks the program.
  example: |
    #version 120
    vec3 sample = texture2D(gcolor, uv).rgb;
  fix: Rename the declaration and its uses (`sampleColor`).
EP312:
  name: keyword-identifier
  severity: error
  summary: A keyword of the program's own GLSL version names something
  what: Under the program's `#version`, the word a declaration uses as its name is a keyword or a reserved word, for example `sample` under `#version 400`, or `packed` under `#version 120`.
  why: Every conforming compiler rejects the program; the driver's message (`syntax error, unexpected SAMPLE`) rarely says that the name is the problem.
  example: |
    #version 400 compatibility
    float sample = 0.5;
  fix: Rename the declaration and its uses.
EP313:
  name: version-not-first
  severity: warning
  summary: "`#version` is not the first line of the program"
  what: In a program file, a line other than blank lines and comments (a `#define`, an `#include`, code) comes before the `#version` directive.
  why: The GLSL specification allows only comments and white space before `#version`. Iris moves `#version` to the top, so the pack works there, but compilers, validators and other loaders reading the file as it is reject it.
  example: |
    #define PROGRAM_COMPOSITE
    #version 330 compatibility
  fix: Move the `#version` line to the top of the file.
EP314:
  name: duplicate-version
  severity: warning
  summary: A program file has more than one `#version` line
  what: A second `#version` directive appears in the same program file, even if it sits in a different `#if` branch than the first.
  why: GLSL allows one `#version` per shader. Iris keeps only the active lines, but any tool that reads the raw file (editors, validators, OptiFine-era loaders) sees two.
  example: |
    #ifdef MC_GL_VENDOR_ATI
    #version 130
    #else
    #version 120
    #endif
  fix: Keep one `#version` line at the top and select features with macros (`__VERSION__`, `MC_GL_*`) instead.
EP315:
  name: extension-after-code
  severity: warning
  summary: An `#extension` line comes after code
  what: In a program file, an `#extension` directive follows the first line of code that is not a preprocessor directive (a declaration, a function, …).
  why: Mesa rejects the program ("#extension directive is not allowed in the middle of a shader") while glslang only warns. Iris hoists every active `#extension` to the top, so the pack works there but not with other loaders or tools.
  example: |
    #version 330
    uniform sampler2D colortex0;
    #extension GL_ARB_shader_texture_lod : enable
  fix: Move the `#extension` line right after `#version`, before any declaration.
