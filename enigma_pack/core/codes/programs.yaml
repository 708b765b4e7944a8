EP260:
  name: no-program
  severity: error
  summary: A required pass has no program in any layer
  what: Neither the sub-bundle, the pack nor the engine pack has a program for the pass, following the fallback chain.
  why: The engine pack normally guarantees every pass a program; this means the fallback rules cut a chain short.
  example: 'fallback_rule.json maps "final" to a program that exists nowhere'
  fix: Add the program, or restore the fallback chain to end at a program the engine pack provides.
EP261:
  name: half-program
  severity: warning
  summary: A program has only one of its vertex/fragment halves
  what: A geometry program needs both a `.vsh` and a `.fsh` file; with one of them missing the program is skipped and the fallback chain continues.
  why: Iris treats a `.vsh` without `.fsh` as absent; a lone `.fsh` makes Iris synthesize a legacy vertex shader, which enigma-pack does not do for geometry programs.
  example: "shaders/gbuffers_water.fsh exists, shaders/gbuffers_water.vsh does not"
  fix: Add the missing half, or delete the lone file so the fallback is explicit.
EP262:
  name: unknown-program-file
  severity: warning
  summary: A program file whose name no pass uses
  what: The file has a program extension (`.vsh`, `.fsh`, `.gsh`, `.csh`) but its name is not a program of the Iris table, an array slot (`composite` … `composite99`) or a compute name.
  why: A misspelt program name is silently never run.
  example: shaders/composit1.fsh
  fix: Rename it (the help suggests the nearest program name) or move it into `lib/`.
EP263:
  name: compute-gap
  severity: warning
  summary: A compute program after a gap in the letter sequence
  what: Compute programs of a slot run as `X.csh`, `X_a.csh`, `X_b.csh` … and the scan stops at the first missing letter.
  why: Iris never dispatches the programs after the gap.
  example: "composite_a.csh and composite_c.csh, but no composite_b.csh"
  fix: Rename the files so the letters have no gap.
EP264:
  name: bad-fallback-rule
  severity: error
  summary: "`fallback_rule.json` has a malformed entry"
  what: A fallback entry is not a program name or null.
  why: The rule cannot be followed.
  example: '{"fallbacks": {"gbuffers_water": 3}}'
  fix: Map each program to the name of its fallback program, or to null for a root.
EP265:
  name: fallback-cycle
  severity: error
  summary: Fallback rules form a cycle
  what: Following the fallbacks of `fallback_rule.json` leads back to the start.
  why: A cyclic chain never reaches a root; enigma-pack cuts it at the first program.
  example: '{"fallbacks": {"gbuffers_water": "gbuffers_terrain", "gbuffers_terrain": "gbuffers_water"}}'
  fix: Make the chain end at a program with a null fallback.
EP266:
  name: unknown-sub-bundle
  severity: error
  summary: The selected sub-bundle does not exist
  what: "`--sub-bundle` or `shaderbundle.yml` names a folder that is not under `shaders/bundle/`."
  why: The selection would silently fall back to the base programs.
  example: enigma-pack build MyPack --sub-bundle hig_quality
  fix: Use one of the folders listed in the help line.
EP267:
  name: unknown-dimension
  severity: error
  summary: The selected dimension has no program folder
  what: "`--dimension` names a folder or dimension the pack does not have."
  why: The build would silently use the base programs.
  example: enigma-pack build MyPack --dimension world-2
  fix: Use `overworld`, `nether`, `end` or a folder name of the pack.
EP268:
  name: bad-selection-file
  severity: error
  summary: "`shaderbundle.yml` is malformed"
  what: The persisted selection file beside the pack is not a YAML mapping with `sub_bundle`, `profile` and `options`.
  why: The selection cannot be applied.
  example: "profile: [HIGH, LOW]"
  fix: "Write e.g. `profile: HIGH`, `sub_bundle: low`, `options: {SHADOWS: true}`."
EP269:
  name: disabled-program
  severity: info
  summary: A program is disabled by `program.<name>.enabled` or a profile
  what: The program's files are treated as absent, so its pass falls back or does not run.
  why: This is how packs switch passes off per option; the note says which expression did it.
  example: "program.composite2.enabled = BLOOM   (BLOOM is off)"
  fix: Nothing, if intended.
EP270:
  name: mod-program-file
  severity: info
  summary: A program file another mod reads, not Iris
  what: The file's name is a program of a mod with its own shader support — `clrwl_*` (Colorwheel), `physics_ocean` (Physics Mod) — which loads it from the pack when that mod is installed.
  why: Iris never runs it, so enigma-pack does not build it into a pass or render it; the note says the file is known, where an unknown name would be EP262.
  example: shaders/world0/clrwl_gbuffers.fsh
  fix: Nothing; the mod uses it.
