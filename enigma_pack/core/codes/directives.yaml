EP170:
  name: directive-whitespace
  severity: warning
  summary: Whitespace inside a `RENDERTARGETS` or `DRAWBUFFERS` list
  what: The value of a draw-buffer comment directive has spaces (or tabs) between its entries.
  why: Iris parses each comma-separated part of `RENDERTARGETS` without trimming it, so `0, 1` fails to load; in `DRAWBUFFERS` every character is one buffer, so a space becomes an invalid buffer. enigma-pack reads the unambiguous meaning.
  example: "/* RENDERTARGETS: 0, 1 */"
  fix: "Remove the inner spaces: `/* RENDERTARGETS: 0,1 */`."
EP171:
  name: render-target-out-of-range
  severity: error
  summary: A render target index does not exist
  what: A draw-buffer directive lists an index of 16 or more, or a const directive names a target past the last one (`colortex16Format`, `shadowcolor8Clear`, `depthtex3Format`, `shadowtex2Format`).
  why: There are 16 colour targets (`colortex0` … `colortex15`), 3 depth textures, 2 shadow depth textures and 8 shadow colour targets; Iris refuses to load a pass that writes a missing target.
  example: "/* RENDERTARGETS: 0,16 */"
  fix: Use an index inside the range the message names.
EP172:
  name: malformed-directive-value
  severity: error
  summary: A comment directive's value cannot be read
  what: "`RENDERTARGETS` takes a comma-separated list of integers, `DRAWBUFFERS` one digit per buffer, and `DEPTH_TEST`, `DEPTH_WRITE`, `CULLFACE`, `BLEND` take exactly one word."
  why: Iris fails to load the program (a number format error, or an invalid buffer index for a non-digit in `DRAWBUFFERS`).
  example: "/* DRAWBUFFERS:0,1 */"
  fix: "Write the value in the form above, e.g. `/* DRAWBUFFERS:01 */` or `/* RENDERTARGETS: 0,1 */`."
EP173:
  name: duplicate-render-target
  severity: error
  summary: A render target is listed twice in one draw-buffer directive
  what: The same colortex index appears more than once in `RENDERTARGETS` or `DRAWBUFFERS`.
  why: Two fragment outputs would write the same attachment; the framebuffer cannot be built.
  example: "/* RENDERTARGETS: 0,2,0 */"
  fix: Remove the repeated index.
EP174:
  name: empty-render-targets
  severity: warning
  summary: A draw-buffer directive lists no render targets
  what: "`/* RENDERTARGETS: */` or `/* DRAWBUFFERS: */` has an empty value."
  why: A gbuffers program then writes no colour at all (depth only), and Iris refuses to load a composite-type pass without a colour output. This is rarely intended.
  example: "/* RENDERTARGETS: */"
  fix: List the targets the program writes, or remove the directive to get the default (`colortex0`).
EP175:
  name: unknown-directive-word
  severity: error
  summary: A render-state comment directive has an unknown value
  what: "`DEPTH_TEST` takes NEVER, LESS, EQUAL, LEQUAL, GREATER, NOTEQUAL, GEQUAL, ALWAYS or OFF; `DEPTH_WRITE` true or false; `CULLFACE` BACK, FRONT or NONE; `BLEND` ADD, SUBTRACT, REVERSE_SUBTRACT, MIN or MAX."
  why: The pass's pipeline state cannot be built from a word it does not know.
  example: "/* DEPTH_TEST: LESSEQUAL */"
  fix: Use one of the listed words (case does not matter).
EP176:
  name: shadowed-comment-directive
  severity: warning
  summary: A comment directive is ignored because a later one decides
  what: Only the last occurrence of `KEY:` in a program's fragment source counts; of `RENDERTARGETS` and `DRAWBUFFERS` only the one that comes later. An earlier directive is ignored, even when the later occurrence is not a valid directive.
  why: The targets or state you wrote first never take effect, which is usually a leftover from copying or an include that declares its own directive.
  example: |-
    /* DRAWBUFFERS:01 */
    ...
    /* RENDERTARGETS: 0,1,2 */
  fix: Keep one directive per program, at the end of the fragment source.
EP177:
  name: broken-comment-directive
  severity: warning
  summary: A comment directive is not inside a `/* */` block comment
  what: The last `KEY:` of a directive sits in a `//` line comment, or a `/*` comment that is never closed with `*/`.
  why: "Iris (and enigma-pack) only read directives written as `/* KEY: value */`; this one is silently ignored."
  example: "// RENDERTARGETS: 0,1"
  fix: "Write it as a block comment: `/* RENDERTARGETS: 0,1 */`."
EP178:
  name: const-directive-type
  severity: warning
  summary: A const directive is declared with a type Iris does not accept
  what: The directive has the right name but another GLSL type than Iris expects (`const int shadowDistance` instead of `const float`), or an HLSL type name (`float4`, `float2`, `int3`). enigma-pack uses the value, since its meaning is clear.
  why: Iris applies a const directive only when its declared type matches exactly; a wrong type is logged and the setting keeps its default, and HLSL type names are not recognised as directives at all.
  example: "const int shadowDistance = 128;"
  fix: "Declare it with the type the message names: `const float shadowDistance = 128.0;`."
EP179:
  name: const-directive-ignored
  severity: warning
  summary: A const directive's value cannot be used, so it is ignored
  what: The value is not a literal of the kind the directive takes (an expression, a name where a number belongs, a fractional value for an integer setting, a vector with the wrong number of components).
  why: Iris only reads plain literals; the setting keeps its default, as it does in Iris.
  example: "const float shadowDistance = 16.0 * 8.0;"
  fix: Write a plain literal of the right kind, e.g. `128.0` or `vec4(0.0, 0.0, 0.0, 1.0)`.
EP180:
  name: const-value-iris-incompatible
  severity: warning
  summary: A const directive's value is written in a form Iris cannot read
  what: The value's meaning is clear but Iris's parser rejects it, e.g. `2048.0` for an integer setting or the one-argument `vec4(0.0)` for a clear colour. enigma-pack accepts it.
  why: Iris ignores the directive (for integers) or fails to load the pack (a short vector raises an index error).
  example: "const vec4 colortex1ClearColor = vec4(1.0);"
  fix: Write integers without a fraction and vectors with every component.
EP181:
  name: unknown-format
  severity: error
  summary: A render-target format name is unknown
  what: A `…Format` const directive names a format that is neither an Iris internal-format name (`RGBA16F`, `R11F_G11F_B10F`, …), a sized depth format, nor one of the DXGI names of the seed's ShaderBundles (`R16G16B16A16_FLOAT`, …).
  why: The target cannot be allocated; Iris falls back to the default format with a warning, which silently changes precision.
  example: "const int colortex0Format = RGBA16FF;"
  fix: Use a known format name (the help line suggests the nearest one).
EP182:
  name: format-kind-mismatch
  severity: error
  summary: A depth format on a colour target, or a colour format on a depth target
  what: "`colortexN` and `shadowcolorN` need colour formats; `depthtexN` and `shadowtexN` need depth formats (`DEPTH_COMPONENT24`, `D32_FLOAT`, …)."
  why: A framebuffer cannot attach a texture of the wrong kind at that point.
  example: "const int colortex3Format = D32_FLOAT;"
  fix: Pick a format of the right kind for the target.
EP183:
  name: const-value-clamped
  severity: warning
  summary: A const directive's value is outside its range and was clamped
  what: The value lies outside the range the setting allows (`ambientOcclusionLevel` is 0 to 1); the nearest allowed value is used, as Iris does.
  why: The effect you asked for is not the one you get.
  example: "const float ambientOcclusionLevel = 2.0f;"
  fix: Write a value inside the range.
EP184:
  name: const-directive-near-miss
  severity: warning
  summary: A const looks like a misspelt directive name
  what: The const's name differs from a directive name only in letter case or by one character, and is declared with a compatible type.
  why: Directive names are case-sensitive and matched exactly; a misspelt one is an ordinary constant and the setting silently keeps its default.
  example: "const int shadowMapResoluton = 2048;"
  fix: Correct the name (the help line suggests the directive), or rename the constant so it no longer resembles one.
EP185:
  name: const-value-out-of-range
  severity: error
  summary: A const directive's value is impossible
  what: A resolution or work-group count that is zero or negative, or a non-positive `workGroupsRender` scale.
  why: No texture or dispatch of that size exists; the setting is ignored.
  example: "const int shadowMapResolution = 0;"
  fix: Use a positive value.
EP186:
  name: const-directive-index-out-of-range
  severity: warning
  summary: A const directive names a render target index that does not exist
  what: "A `const` line looks like a render-target directive (`colortex16Format`, `shadowcolor8Clear`, …) but the index is beyond the last target."
  why: Iris reads only colortex0–15, depthtex0–2, shadowtex0–1 and shadowcolor0–7; the line is ignored, often a leftover for another mod's extra buffers.
  example: "const int colortex16Format = RGBA16;"
  fix: Use an existing index, or guard the line so it is not seen (const directives are read even inside block comments).
