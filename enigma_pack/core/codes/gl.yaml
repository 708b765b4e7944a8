# Codes of the GL driver side of `enigma-pack lint` (EP400–EP429): results of compiling and linking
# each resolved program through a real driver (Mesa llvmpipe in CI), mapped back to pack file:line.
EP400:
  name: driver-unavailable
  severity: error
  summary: No GL driver could be started, so programs were not compiled
  what: "`enigma-pack lint` compiles every program through a real OpenGL driver on a headless EGL context. The context could not be created: EGL, Mesa's DRI driver or moderngl is missing, or the driver process died."
  why: Without a driver only the front end's own checks ran; errors that only the GLSL compiler finds (types, undeclared names, stage interfaces) went unchecked.
  example: "No GL driver: cannot create an EGL context (libEGL.so.1: cannot open shared object file)"
  fix: Install Mesa's EGL and software GL driver (`apt-get install libegl1 libgl1-mesa-dri`), or pass `--no-driver` to lint without compiling.
EP401:
  name: glsl-compile-error
  severity: error
  summary: The GL driver rejects a shader stage
  what: Compiling a flattened program stage failed; the driver's message is shown at the pack file and line it came from.
  why: A stage that does not compile fails the whole program in game (Iris reports "Failed to compile shaders" and keeps the previous pack).
  example: "shaders/lib/common.glsl:4:21: EP401 fragment shader of `composite`: `undefinedVar' undeclared"
  fix: Fix the GLSL at the reported line; the note names the driver that reported it.
EP402:
  name: glsl-compile-warning
  severity: warning
  summary: The GL driver warns about a shader stage that compiles
  what: "A stage compiled, but its info log carries a warning (an unsupported `#extension … : warn`, a variable used uninitialized, …)."
  why: Warnings on one driver are often errors on another, and an uninitialized value renders differently per driver.
  example: "shaders/composite.fsh:6:11: EP402 fragment shader of `composite`: `i' used uninitialized"
  fix: Change the code so the driver has nothing to warn about (initialize the variable, drop or guard the extension).
EP403:
  name: glsl-link-error
  severity: error
  summary: The program's stages compile but do not link
  what: Linking the compiled stages of one program failed, e.g. a fragment input the vertex stage declares with another type, or a stage without `main`.
  why: A program that does not link is unusable, exactly like one that does not compile.
  example: "EP403 Linking `composite`: vertex shader output `texcoord' declared as type `vec3', but fragment shader input declared as type `vec2'"
  fix: Make the stages agree on the name, type and qualifiers of every varying, and give each stage a `main`.
EP404:
  name: glsl-link-warning
  severity: warning
  summary: The GL driver warns while linking a program
  what: The program linked, but the link log carries a warning, e.g. a fragment input that the vertex stage never writes.
  why: An unwritten varying holds an undefined value, which differs between drivers.
  example: "EP404 Linking `composite`: fragment shader varying texcoord not written by vertex shader"
  fix: Write every varying the next stage reads, or remove the unused input.
EP405:
  name: lint-driver-limit
  severity: warning
  summary: The program exceeds a resource limit of the lint machine's driver, or needs an extension it lacks
  what: The driver refused the program for a resource limit (shared memory, number of uniforms or samplers) or for an `#extension … require` it does not offer (llvmpipe has no `GL_KHR_shader_subgroup*`), rather than for an error in the code. The other errors of a stage that needs a missing extension are reported under this code too, each with a note that it may follow from it.
  why: Software rasterisers such as llvmpipe have smaller limits and fewer extensions than the GPUs packs target (32 KiB of compute shared memory on llvmpipe, 48 KiB or more on desktop GPUs), so this is not necessarily a bug of the pack.
  example: "Linking `deferred4_a`: Too much shared memory used (36860/32768)"
  fix: Check the limit on the GPUs you support; lower the usage if it is close to theirs too.
EP406:
  name: compute-shared-memory
  severity: warning
  summary: A compute program declares more shared memory than every driver allows
  what: "The program's `shared` variables take more than 32768 bytes, the GL_MAX_COMPUTE_SHARED_MEMORY_SIZE every OpenGL 4.3 driver must offer (NVIDIA offers 49152, Mesa's llvmpipe 32768). enigma-pack renders it anyway where the driver allows less: the largest `shared` arrays move to a per-work-group slice of a shader storage buffer, with `memoryBarrierBuffer()` beside every `barrier()`."
  why: "Drivers with the minimum refuse to link the program (\"Too much shared memory used\"), so the pack fails there in game; storage buffers are slower than shared memory, so the render here costs more than it would in shared memory."
  example: "shaders/program/d4a_generate_sky_sh.csh:22:1: EP406 Compute program `deferred4_a` declares 36864 bytes of shared memory; this driver allows 32768, NVIDIA 49152, the GL minimum 32768; enigma-pack moves array `shared_memory` to a storage buffer to render it here"
  fix: "Keep `shared` data within 32768 bytes: smaller work groups, fewer or narrower elements (a `vec3` array element takes 16 bytes), or a `bufferObject`/image for the large array."
EP407:
  name: fails-as-written
  severity: warning
  summary: A compatibility-profile program fails to compile as written on this driver
  what: >-
    The portable verdict of `lint` compiles each compatibility-profile program (`#version 120`,
    `#version 450 compatibility`, …) a second time as the pack wrote it, through the driver's
    compatibility profile, and reports each error the driver gives that no portability rule
    (EP316–EP319) already explains. The render verdict compiles the core-profile rewrite, which is
    what `enigma-pack render` runs.
  why: Iris on NVIDIA compiles such programs; Mesa and AMD reject them, so players on those drivers see the pack fail.
  example: |
    #version 120
    void main() { vec3 c = vec3(1.0) + 1; gl_FragData[0] = vec4(c, 1.0); }   // int + vec3: NVIDIA only
  fix: Follow the driver's message (it names the construct), or move the program to a core profile (`#version 330 core` and newer).
