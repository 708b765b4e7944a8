# runtime.yaml: codes of the moderngl runtime and `enigma-pack render` (EP430-EP469).
EP430:
  name: gl-context-unavailable
  severity: error
  summary: No headless OpenGL 4.3 context could be created
  what: The runtime asked EGL for a standalone OpenGL 4.3 core context and the system refused, or the driver offers an older OpenGL.
  why: Rendering needs a real GL driver; on a machine without a GPU, Mesa's llvmpipe provides one through EGL.
  example: enigma-pack render   # on a container without libEGL
  fix: Install Mesa's EGL and GL drivers (`apt-get install libegl1 libgl1-mesa-dri`), or run on a machine with a GPU driver.
EP431:
  name: runtime-compile-failed
  severity: error
  summary: A program of the manifest does not compile on the rendering driver
  what: The driver rejected a flattened stage when the runtime compiled the manifest's programs; the message is the driver's, at the pack file and line the source map gives.
  why: A pass whose program does not compile cannot render, so no image is produced.
  example: shaders/composite.fsh:7:5 error `colr` undeclared
  fix: Fix the GLSL at the reported line; `enigma-pack lint` reports the same error for every profile.
EP432:
  name: runtime-link-failed
  severity: error
  summary: A program of the manifest does not link on the rendering driver
  what: Every stage compiled but linking them failed, usually because a fragment input has no matching vertex output or the types differ.
  why: An unlinked program cannot render its pass.
  example: "fragment shader input `texcoord` has no matching output in the vertex shader"
  fix: Declare the same `out`/`in` variables, with the same types, in consecutive stages.
EP433:
  name: target-format-substituted
  severity: warning
  summary: A render target is stored in a different format than the pack asked for
  what: The driver cannot render to the target's format (for example `RGB9_E5`, or a three-channel float format on some drivers), so the runtime stores it with four channels or in `RGBA16F`.
  why: Values read back from the extra channel, and the precision, differ from what Iris gives on a driver that supports the format.
  example: const int colortex2Format = RGB9_E5;
  fix: Use a colour-renderable format such as `RGBA16F` or `R11F_G11F_B10F`.
EP434:
  name: attachment-size-mismatch
  severity: warning
  summary: A pass writes buffers of different sizes
  what: The targets a pass writes (and the depth buffer of a geometry pass) have different sizes, through `size.buffer.*`; the runtime drops the outputs that do not match.
  why: A framebuffer's attachments must share one size; Iris rejects such a composite pass.
  example: size.buffer.colortex4 = 0.5 0.5   # written together with colortex0 at full size
  fix: Give every buffer a pass writes the same `size.buffer` setting, or write the small one in its own pass.
EP435:
  name: custom-texture-unloadable
  severity: warning
  summary: A custom texture cannot be loaded by the runtime
  what: The file of a `texture.<stage>.<name>` entry is missing from the build output, is not a readable PNG, or a raw texture's file is shorter than its declared size and format need.
  why: The sampler reads the render target or a black texture instead, so the image differs from the game.
  example: texture.composite.colortex7 = textures/lut.dat TEXTURE_3D RGBA8 64 64 64 RGBA UNSIGNED_BYTE   # file of 1000 bytes
  fix: Check the file and the size, pixel format and pixel type on the raw texture line.
EP436:
  name: resource-texture-unavailable
  severity: warning
  summary: A resource-location texture is not available in the runtime
  what: A custom texture names a Minecraft resource (`minecraft:textures/...`) other than the dynamic lightmap; the headless runtime has no resource packs.
  why: The sampler reads black instead of the game's texture.
  example: texture.gbuffers.gaux1 = minecraft:textures/environment/sun.png
  fix: Ship the texture in the pack and reference it by path.
EP437:
  name: uniform-type-mismatch
  severity: warning
  summary: A program declares a built-in uniform with an incompatible type
  what: The program declares a uniform the runtime provides (for example `sunPosition`) with a type whose component count differs from Iris's, so the runtime leaves it unset (zero).
  why: The program reads zero where Iris would also fail to provide the value.
  example: uniform vec2 sunPosition;   // Iris gives a vec3
  fix: Declare the uniform with Iris's type.
EP438:
  name: custom-uniform-failed
  severity: warning
  summary: A custom uniform could not be computed in this frame
  what: Evaluating a `uniform.*` or `variable.*` expression of shaders.properties failed (an input the runtime does not provide, or a dependency cycle), so the uniform is left unset.
  why: Programs reading it see zero.
  example: uniform.float.fade = smooth(unknownInput, 2.0)
  fix: Use only built-in uniforms and earlier custom variables in the expression.
EP439:
  name: scene-unloadable
  severity: error
  summary: The scene cannot be loaded
  what: The `--scene` name is not a built-in scene, or the YAML file is missing or malformed.
  why: Nothing can be rendered without a scene.
  example: enigma-pack render --scene sunsett
  fix: Pass a built-in scene name (`default`, ...) or the path of a scene YAML file.
EP440:
  name: render-failed
  severity: error
  summary: The driver rejected a pass while rendering
  what: A draw, dispatch or copy of a pass failed on the driver (an incomplete framebuffer, a dispatch the driver refuses).
  why: The frame cannot be completed.
  example: Pass `composite3` failed on the driver
  fix: Check the pass's targets and formats; report the manifest if the pack is valid.
EP441:
  name: per-buffer-blend-unavailable
  severity: warning
  summary: Per-buffer blend modes cannot be applied on this driver
  what: A pass blends its attachments differently (`blend.<program>.<buffer>`), but the runtime could not reach the driver's per-buffer blend entry points, so every attachment blends like the first.
  why: Buffers meant to be written without blending are blended (or the reverse).
  example: blend.gbuffers_water.colortex4 = off
  fix: Render with a driver that exposes OpenGL 4.0 per-buffer blending through EGL or GLX.
EP442:
  name: unallocated-attachment
  severity: warning
  summary: A pass writes a target the manifest does not allocate
  what: A pass lists an attachment whose target is missing from the manifest's `targets`, so its output is dropped.
  why: The manifest is inconsistent; a manifest built by enigma-pack never does this.
  example: '"attachments": [{"slot": 0, "target": "colortex9"}] with no `colortex9` target'
  fix: Rebuild the manifest with `enigma-pack build`.
EP443:
  name: render-output-unwritable
  severity: error
  summary: The rendered image cannot be written
  what: Writing the PNG to the `-o` path failed (a missing permission, a path that is a folder).
  why: The render result would be lost.
  example: enigma-pack render -o /readonly/render.png
  fix: Choose a writable output path.
EP444:
  name: non-finite-output
  severity: error
  summary: A pass wrote NaN or Inf into a float render target
  what: With `--check-finite`, the runtime reads back every float target after each pass; this pass is the first whose output holds NaN or infinite values. The message gives the target, its side, the number of affected pixels and the first one (from the top left).
  why: Non-finite values spread through every later pass that samples or blends them (blurs, bloom, temporal accumulation) and usually end as black or flickering pixels far from the cause.
  example: 'vec3 dir = normalize(vec3(0.0)); // 0/0 in composite1 -> NaN in colortex3'
  fix: Guard the divisions, `normalize` of possibly-zero vectors, and `sqrt`, `log`, `pow` and `acos` arguments of the named program (for example `max(x, 1e-6)`).
EP445:
  name: target-dump-unwritable
  severity: error
  summary: The target dump cannot be written
  what: Writing a PNG of `--dump-targets DIR` failed (a missing permission, a path that is a file); the dump stops at that file.
  why: The dump would be incomplete.
  example: enigma-pack render --dump-targets /readonly/dump
  fix: Pass a writable folder to `--dump-targets`.
EP446:
  name: timer-queries-unavailable
  severity: warning
  summary: The driver offers no GL timer queries
  what: '`--timings` wraps each pass in a `GL_TIME_ELAPSED` query, and this driver refused to create one.'
  why: No pass timings can be reported.
  example: enigma-pack render --timings   # on a driver without ARB_timer_query
  fix: Render with a driver that supports OpenGL timer queries (every OpenGL 4.3 driver should).
EP447:
  name: no-cull-camera
  severity: error
  summary: '`--cull-camera` was given but the scene has no `cull_camera`'
  what: '`--cull-camera` culls terrain regions with the scene''s second camera, and the scene file defines none.'
  why: There is no camera to cull with.
  example: enigma-pack render --scene default --cull-camera
  fix: 'Add a `cull_camera:` mapping (the fields of `camera:`) to the scene file, or leave out `--cull-camera`.'
EP448:
  name: pass-time-limit
  severity: error
  summary: A pass (or the compile) ran past the time limit and was stopped
  what: 'With `--timeout SECONDS` (and in `check`, by default) the GL work runs in a child process that finishes each pass before the next; a pass, or the compile of the programs, that takes longer than the limit is stopped by ending that process. The diagnostic names the pass and its program, at the program''s `main`.'
  why: A shader with an endless (or very long) loop would otherwise hang the command until a CI job's own timeout kills it with nothing reported.
  example: 'for (int i = 0; i >= 0; i += 0) { c += 1.0; }   // in composite.fsh: never ends'
  fix: Bound the loop (a compile-time count, or an early `break`). If the pass is only slow at this size, raise the limit with `--timeout SECONDS` (`timeout:` in enigma-check.yaml; 0 turns it off).
EP449:
  name: gl-process-died
  severity: error
  summary: The GL process died while rendering (the driver crashed)
  what: The child process that renders under a time limit ended without an answer — a signal (a driver crash, out of memory) or an exit — while it ran the pass named.
  why: Without a child process the crash would have ended enigma-pack itself with no diagnostic.
  example: 'a driver bug that segfaults on a program: EP449 names the pass it was in'
  fix: Look at the program of the pass named; try another driver (`--fullscreen fragment`, another GPU) to tell a driver bug from a pack bug.
EP450:
  name: target-memory-ceiling
  severity: error
  summary: The render targets would need more GPU memory than the ceiling allows
  what: Creating a render target (a `colortex`, a shadow map, a depth buffer) would take the GPU memory of all targets past `ENIGMA_PACK_MAX_TARGETS_MB` (8192 MiB by default); the render stops before allocating it.
  why: A pack (or a `--size`) that asks for enormous targets would otherwise exhaust the GPU's memory, or the host's on a CPU rasteriser, and end in a driver error or the out-of-memory killer.
  example: 'const int shadowMapResolution = 65536;   // 16 GiB of shadow depth'
  fix: Lower the target's size (`size.buffer.*`, `shadowMapResolution`, the render `--size`), or raise the ceiling with `ENIGMA_PACK_MAX_TARGETS_MB=N`.
