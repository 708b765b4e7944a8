# check.yaml: codes of `enigma-pack check`, the CI gate (EP500-EP519). Case verdicts (EP509-EP517)
# are the `code` of a case in the report; the others are diagnostics printed like lint's.
EP500:
  name: check-config-invalid
  severity: error
  summary: '`enigma-check.yaml` is not a valid configuration file'
  what: The file is not valid YAML, its top level is not a mapping, or a key appears twice.
  why: The gate cannot know which scenes and profiles to check, so it checks nothing rather than the wrong set.
  example: 'scenes: [default, showcase_noon_water'
  fix: Fix the YAML at the reported line; the top level is a mapping of `scenes`, `profiles`, `size`, `goldens` and `tolerance`.
EP501:
  name: check-config-unknown-key
  severity: error
  summary: '`enigma-check.yaml` has a key the gate does not know'
  what: 'A top-level key other than `scenes`, `profiles`, `size`, `goldens` and `tolerance`, or a `tolerance` key other than `mean`, `pixel` and `share`.'
  why: A misspelt key would otherwise be ignored silently and the gate would check the defaults instead of what the author asked for.
  example: 'scene: [default]   # `scenes`'
  fix: Use the key the did-you-mean names, or remove the line.
EP502:
  name: check-config-wrong-type
  severity: error
  summary: A value in `enigma-check.yaml` has the wrong type or is out of range
  what: '`scenes` must be a list of scene names or pack-relative YAML files, `profiles` a list of profile names (or null), `size` `[width, height]` or `WxH`, `goldens` a folder path, and `tolerance` numbers (`mean` >= 0, `pixel` 0..255, `share` 0..1).'
  why: The gate cannot run with a value it cannot interpret.
  example: 'size: 160'
  fix: Write the value in the form the message gives.
EP503:
  name: check-scene-outside-pack
  severity: error
  summary: A scene file named by `enigma-check.yaml` lies outside the pack
  what: The path climbs above the pack root with `..`, is absolute, or is a symlink that resolves outside the pack.
  why: A pack's checks must be reproducible from the pack alone, and a configuration must not read arbitrary files.
  example: 'scenes: [../common/noon.yaml]'
  fix: Move the scene file into the pack (for example `scenes/noon.yaml`) and name it relative to the pack root.
EP504:
  name: check-scene-not-found
  severity: error
  summary: A scene of the check set does not exist
  what: The name is not a built-in scene and no such YAML file exists in the pack (or, given with `--scene`, on disk).
  why: The cases of that scene cannot run; they are reported as ERROR.
  example: 'scenes: [showcase_noon_watr]'
  fix: Use a name `enigma-pack render --scene` accepts, or the pack-relative path of a scene YAML file.
EP505:
  name: check-duplicate-scene
  severity: error
  summary: Two scenes of the check set share one golden image name
  what: A scene is listed twice, or two scene files have the same file name in different folders; goldens are named after the scene (`GOLDENS/<profile>/<scene>.png`).
  why: Both cases would compare against, and overwrite, the same golden.
  example: 'scenes: [a/noon.yaml, b/noon.yaml]'
  fix: List each scene once and give scene files distinct names.
EP506:
  name: check-no-cases
  severity: error
  summary: The check set is empty
  what: '`scenes` is an empty list, so there is nothing to render and compare.'
  why: A gate that checks nothing would always pass.
  example: 'scenes: []'
  fix: List at least one scene, or remove `scenes` to check the `default` scene.
EP507:
  name: check-build-failed
  severity: error
  summary: The pack does not build for a profile of the check set
  what: Building the manifest for the profile reported errors (printed above); no scene of that profile can be rendered.
  why: Every case of the profile is reported as ERROR.
  example: enigma-pack check PACK --profile HGIH
  fix: Fix the errors `enigma-pack build PACK --profile NAME` reports.
EP508:
  name: check-render-failed
  severity: error
  summary: The runtime could not render a case
  what: A program did not compile or link on the rendering driver, a pass failed on the driver, or no OpenGL context could be created.
  why: There is no image to compare.
  example: shaders/composite.fsh:6:12 error `undeclaredValue` undeclared
  fix: Fix the errors printed above; `enigma-pack render PACK --scene NAME` reproduces one case.
EP509:
  name: check-golden-missing
  severity: error
  summary: A case has no golden image
  what: '`GOLDENS/<profile>/<scene>.png` does not exist. The render is in the report.'
  why: A case without a golden cannot regress, so the gate fails until one is recorded.
  example: enigma-pack check PACK --scene sunset
  fix: Review the render in the report, then run `enigma-pack check PACK --update-goldens` and commit the goldens.
EP510:
  name: check-image-differs
  severity: error
  summary: A render differs from its golden image beyond the tolerance
  what: 'Per pixel the difference is the largest absolute difference of the R, G and B channels (0..255). The case fails when the mean over all pixels exceeds `tolerance.mean` (default 1.5) or more than `tolerance.share` (default 1 %) of the pixels differ by more than `tolerance.pixel` (default 24).'
  why: A shader change altered the image; the report shows golden, render and an amplified heat map of the difference.
  example: 'default/noon: mean |Δ| 6.20 (> 1.5), 12.4 % of pixels over 24 (> 1 %)'
  fix: If the change is wanted, run with `--update-goldens` and commit the new goldens; otherwise find the cause where the heat map is bright.
EP511:
  name: check-size-differs
  severity: error
  summary: A golden image has another size than the render
  what: The golden was recorded at a different `size` than the check renders now.
  why: Images of different sizes cannot be compared pixel by pixel.
  example: 'golden is 160x90, render is 96x54'
  fix: Render at the golden's size (`size:` in `enigma-check.yaml` or `--size`), or re-record the goldens with `--update-goldens`.
EP512:
  name: check-renderer-differs
  severity: warning
  summary: A golden image was recorded on another GL renderer
  what: 'The golden''s sidecar (`<scene>.json`) names another `GL_RENDERER` than the one rendering now. The images are compared and the numbers reported, but the case only warns.'
  why: Drivers round, approximate transcendental functions and hash noise differently, so pixels differ across drivers even when nothing changed; a golden is binding only on the renderer that recorded it.
  example: 'golden from `NVIDIA H100 80GB HBM3/PCIe/SSE2`, rendering on `llvmpipe (LLVM 15.0.6, 256 bits)`'
  fix: Record goldens on the renderer CI uses (`--update-goldens` on that machine), or keep one goldens folder per renderer (`--goldens`).
EP513:
  name: check-golden-unreadable
  severity: error
  summary: A golden image cannot be read
  what: The golden file exists but is not a readable PNG.
  why: The case cannot be compared.
  example: goldens/default/noon.png (0 bytes)
  fix: Restore the file from version control, or re-record it with `--update-goldens`.
EP514:
  name: check-golden-unwritable
  severity: error
  summary: A golden image or its sidecar cannot be written
  what: '`--update-goldens` could not write `GOLDENS/<profile>/<scene>.png` or `.json` (a missing permission, a path that is a file).'
  why: The golden stays as it was.
  example: enigma-pack check PACK --update-goldens --goldens /readonly
  fix: Pass a writable `--goldens` folder.
EP515:
  name: check-report-unwritable
  severity: error
  summary: The check report cannot be written
  what: The report folder (`--report`, default `check-report/`) or a file in it could not be created; an earlier report there is left as it was.
  why: CI has no report to publish.
  example: enigma-pack check PACK --report /readonly/report
  fix: Pass a writable `--report` folder.
EP516:
  name: check-sidecar-unreadable
  severity: warning
  summary: A golden image has no readable sidecar
  what: '`GOLDENS/<profile>/<scene>.json` is missing or is not the JSON `--update-goldens` writes, so the renderer that recorded the golden is unknown; the case is compared as if it were this renderer.'
  why: A golden from another driver would fail the case although nothing changed.
  example: goldens/default/noon.json missing
  fix: Re-record the golden with `--update-goldens`, which writes the sidecar.
EP517:
  name: check-golden-written
  severity: info
  summary: '`--update-goldens` recorded a golden image'
  what: The render of the case was written as its golden (PNG and sidecar, each atomically); the report compares it with the golden it replaced, if any.
  why: Goldens change only when asked.
  example: enigma-pack check PACK --update-goldens
  fix: Review the report's diff column, then commit the goldens folder.
EP518:
  name: check-shard-unreadable
  severity: error
  summary: A shard's report cannot be read for `check --merge`
  what: "`check --merge DIR …` reads each DIR/results.json that `check --shard K/N --report DIR` wrote; this one is missing or is not valid JSON."
  why: A merged report without one shard's cases would pass a grid that was never checked whole.
  example: enigma-pack check MyPack --merge shard-1 shard-2 --report check-report
  fix: Pass the report folders of every shard (download each runner's artifact first).
