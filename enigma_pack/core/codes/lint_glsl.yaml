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
EP316:
  name: gpu-shader4-without-extension
  severity: warning
  summary: A `GL_EXT_gpu_shader4` function or type in a GLSL 1.x program that does not enable the extension
  what: >-
    A `#version` 110/120 program calls a function `GL_EXT_gpu_shader4` adds (`texelFetch2D`, `textureSize2D`, `texture2DArray`, `texture2DLodOffset`, `shadowCube`, …) or declares `unsigned int`, without `#extension GL_EXT_gpu_shader4 : enable`.
  why: NVIDIA's compiler accepts these in any 1.x program, so the pack runs in Iris on NVIDIA; Mesa and AMD reject the program ("no function with name 'texelFetch2D'"). enigma-pack renders it anyway (the compat rewrite maps each name onto GLSL 3.30 core), so this is a portability warning, not a render failure.
  example: |
    #version 120
    uniform sampler2D colortex0;
    void main() { gl_FragData[0] = texelFetch2D(colortex0, ivec2(gl_FragCoord.xy), 0); }
  fix: >-
    Add `#extension GL_EXT_gpu_shader4 : enable` right after `#version`, or move the program to `#version 130` and call the core names (`texelFetch`, `textureSize`, `uint`).
EP317:
  name: integer-operator-before-130
  severity: warning
  summary: Integer `%` or a bit operator in a GLSL 1.x program
  what: A `#version` 110/120 program uses `%`, `<<`, `>>`, `&`, `|`, `^`, `~` (or their assignment forms), which GLSL 1.30 introduced, without enabling `GL_EXT_gpu_shader4`. Reported once per line.
  why: NVIDIA accepts the operators in any version; Mesa and AMD reject the program ("operator '%' is reserved in GLSL 1.20").
  example: |
    #version 120
    int cell = int(gl_FragCoord.x) % 4;
  fix: >-
    Add `#extension GL_EXT_gpu_shader4 : enable`, or use `#version 130`; `mod()` on floats works in every version.
EP318:
  name: interpolation-qualifier-before-130
  severity: warning
  summary: A `flat` or `noperspective` qualifier in a GLSL 1.x program
  what: A `#version` 110/120 program declares a `flat varying` (or `noperspective varying`) without enabling `GL_EXT_gpu_shader4`.
  why: NVIDIA accepts the qualifier; Mesa and AMD reject the declaration as a syntax error.
  example: |
    #version 120
    flat varying float blockId;
  fix: >-
    Add `#extension GL_EXT_gpu_shader4 : enable`, or use `#version 130` with `flat in` / `flat out`.
EP319:
  name: explicit-lod-in-fragment-before-130
  severity: warning
  summary: An explicit-LOD texture lookup in a GLSL 1.x fragment shader
  what: >-
    A `#version` 110/120 fragment shader calls `texture2DLod`, `texture3DLod`, `textureCubeLod`, `shadow2DLod`, … without `#extension GL_ARB_shader_texture_lod : enable` (or `GL_EXT_gpu_shader4`). GLSL 1.20 allows these in vertex shaders only.
  why: NVIDIA accepts them in fragment shaders; Mesa and AMD reject the program ("no matching function").
  example: |
    #version 120
    uniform sampler2D colortex0;
    varying vec2 uv;
    void main() { gl_FragData[0] = texture2DLod(colortex0, uv, 2.0); }
  fix: >-
    Add `#extension GL_ARB_shader_texture_lod : enable` after `#version`, or use `#version 130` and `textureLod`.
