# bench.yaml: codes of `enigma-pack bench` (EP520-EP539).
EP520:
  name: bench-duplicate-scene
  severity: error
  summary: Two scenes of one bench run have the same name
  what: Results are keyed by scene name, and two of the `--scene` files (or a file and a built-in scene) declare the same `name:`.
  why: The tables, the plot and the images would mix the two scenes up.
  example: enigma-pack bench --scene a/noon.yaml --scene b/noon.yaml
  fix: Give each scene file its own `name:`.
EP521:
  name: bench-reference-not-measured
  severity: error
  summary: The reference profile is not among the profiles being measured
  what: "`--reference NAME` names a profile, but `--profile` options chose a set without it."
  why: Every profile's image is compared with the reference profile's image of the same scene, so the reference must be rendered too.
  example: enigma-pack bench --profile LOW --reference ULTRA
  fix: Add `--profile NAME` for the reference, or leave `--reference` out (the costliest measured profile is used).
EP522:
  name: bench-output-unwritable
  severity: error
  summary: The bench plot, images or JSON cannot be written
  what: Writing `--plot`, `--images` or `--json` output failed (a missing permission, a full disk, a folder where a file was expected).
  why: The measurements were taken but could not be saved.
  example: enigma-pack bench --plot /readonly/bench.png
  fix: Point the option at a writable path.
