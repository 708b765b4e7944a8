EP201:
  name: missing-include
  severity: error
  summary: An included file does not exist
  what: "`#include` names a file that is neither in the pack nor in the engine library."
  why: Iris refuses to load a pack with a missing include, even inside an inactive `#if` branch, because includes are resolved before the preprocessor runs.
  example: '#include "/lib/noise.glsl"   // shaders/lib/noise.glsl is missing'
  fix: Fix the path (a leading `/` means the pack's `shaders/` folder, otherwise it is relative to the including file) or add the file.
EP202:
  name: include-cycle
  severity: error
  summary: Files include each other in a cycle
  what: Following `#include` lines leads back to a file already being included.
  why: Includes are spliced before preprocessing, so include guards cannot stop the recursion; Iris refuses such a pack.
  example: "lib/a.glsl includes lib/b.glsl, and lib/b.glsl includes lib/a.glsl"
  fix: Remove one include of the cycle; move the shared declarations into a third header both include.
EP203:
  name: include-escapes-root
  severity: error
  summary: An include path leaves the pack root
  what: The include path climbs above `shaders/` with `..`, is a host-absolute path (`C:\…`, `~/…`), or resolves through a symlink to a file outside the pack.
  why: A pack is untrusted input; enigma-pack never reads outside the pack, and the game would not find the file on another machine either.
  example: '#include "../../../../etc/passwd"'
  fix: Keep every included file inside the pack's `shaders/` folder.
EP204:
  name: empty-include
  severity: error
  summary: "`#include` names no file"
  what: An `#include` directive has no path after it.
  why: The directive cannot be resolved.
  example: "#include"
  fix: Write the path in quotes, e.g. `#include "/lib/common.glsl"`.
EP205:
  name: program-too-large
  severity: error
  summary: A program grows beyond the flattening limit
  what: Splicing the includes of a program produced more lines than enigma-pack allows (400 000).
  why: Without include guards, a header included from many places is copied every time; in every-occurrence mode this can grow exponentially.
  example: "a header without `#ifndef` guard included by 20 headers that include each other in layers"
  fix: Add include guards (`#ifndef X / #define X / … / #endif`) or switch `bundle.json` to `"include_mode": "once"`.
