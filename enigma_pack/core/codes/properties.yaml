EP240:
  name: unknown-property-key
  severity: warning
  summary: A `shaders.properties` key that nothing reads
  what: The key is not one of the directive families that Iris, OptiFine or enigma-pack understand.
  why: A misspelt key is silently ignored by the game, so the setting you meant never takes effect.
  example: "blend.gbufers_water = off   # gbufers"
  fix: Correct the key (the help line suggests the nearest known one) or remove it.
EP241:
  name: bad-blend-mode
  severity: error
  summary: A blend mode is malformed or uses an unknown factor
  what: "`blend.<program>` and `blend.<program>.<buffer>` take `off` or exactly four factor names (`src dst srcAlpha dstAlpha`)."
  why: Iris fails to load the pack on a bad factor name (the names are case-sensitive).
  example: "blend.gbuffers_water = SRC_ALPHA ONE_MINUS_SRC_ALPA ONE ONE_MINUS_SRC_ALPHA"
  fix: Use the factor names ZERO, ONE, SRC_COLOR, ONE_MINUS_SRC_COLOR, DST_COLOR, ONE_MINUS_DST_COLOR, SRC_ALPHA, ONE_MINUS_SRC_ALPHA, DST_ALPHA, ONE_MINUS_DST_ALPHA, SRC_ALPHA_SATURATE.
EP242:
  name: blend-double-space
  severity: warning
  summary: Blend factors separated by several spaces
  what: The factors of a blend mode are separated by more than one space.
  why: Iris splits the value on single spaces, so the empty entries make it reject the line; enigma-pack accepts the unambiguous meaning.
  example: "blend.gbuffers_water = SRC_ALPHA  ONE_MINUS_SRC_ALPHA ONE ONE"
  fix: Use exactly one space between factors.
EP243:
  name: bad-property-value
  severity: error
  summary: A property value has the wrong form
  what: The value does not match what its key takes (a boolean, a number list, an enumeration).
  why: The game ignores or rejects malformed values.
  example: "shadowTerrain = yes"
  fix: Write the value in the form the message names.
EP244:
  name: unknown-buffer
  severity: error
  summary: A key names a colour buffer that does not exist
  what: "`blend.*.<buffer>`, `flip.*.<buffer>` and `size.buffer.<buffer>` take `colortex0` … `colortex15` or a legacy alias."
  why: There are 16 colour buffers; other names do not refer to anything.
  example: "blend.composite.colortex16 = off"
  fix: Use an index from 0 to 15 or one of `gcolor gdepth gnormal composite gaux1 gaux2 gaux3 gaux4`.
EP245:
  name: incomplete-property-key
  severity: error
  summary: A two-part key is missing its second part
  what: "`flip.` and `texture.` keys need two parts after the prefix."
  why: Iris crashes on such keys; enigma-pack ignores them.
  example: "flip.composite = true"
  fix: Write `flip.<program>.<buffer>` or `texture.<stage>.<name>`.
EP246:
  name: unknown-texture-stage
  severity: warning
  summary: "`texture.<stage>.…` names an unknown stage"
  what: Custom textures bind per stage, and the stage is not one of setup, begin, shadowcomp, prepare, gbuffers, deferred, composite.
  why: The binding is ignored.
  example: "texture.composit.colortex5 = textures/lut.png"
  fix: Use one of the stage names.
EP248:
  name: required-feature-unsupported
  severity: warning
  summary: "`iris.features.required` names a feature flag enigma-pack does not implement"
  what: The pack requires an Iris feature (custom images, SSBOs, …) that the runtime does not provide, or a name that is not an Iris feature flag at all.
  why: Iris refuses to load a pack whose required feature it lacks; here the pack builds, but the programs that rely on the feature will not render as intended.
  example: iris.features.required = CUSTOM_IMAGES
  fix: List the flag in `iris.features.optional` and guard the code with `#ifdef IRIS_FEATURE_<FLAG>`, or drop the requirement.
