EP300:
  name: property-names-no-program
  severity: warning
  summary: A `shaders.properties` key names a program that does not exist
  what: "`blend.X`, `alphaTest.X`, `scale.X`, `flip.X.Y` or `program.X.enabled` uses a name that is neither a program of the Iris table nor an array slot."
  why: The setting silently applies to nothing, usually because of a typo.
  example: "blend.gbuffers_watr = off"
  fix: Use the program's name; the help suggests the nearest one.
EP301:
  name: written-never-read
  severity: warning
  summary: A colour buffer is written but never read
  what: A program lists the buffer in its draw buffers, yet no later pass samples it (and it is not the final output).
  why: The write costs bandwidth and memory for nothing, or a later pass reads the wrong buffer.
  example: "/* RENDERTARGETS: 0,5 */ in composite, and nothing samples colortex5"
  fix: Drop the buffer from the draw buffers, or sample it where it is meant to be used.
EP302:
  name: read-never-written
  severity: warning
  summary: A colour buffer is sampled but never written
  what: A program samples the buffer, but no pass writes it, so it only ever holds its clear colour.
  why: Usually a wrong index in a sampler name or a missing draw buffer.
  example: "uniform sampler2D colortex9;  // nothing writes colortex9"
  fix: Write it from an earlier pass, or sample the buffer that holds the data.
EP303:
  name: include-style
  severity: warning
  summary: An `#include` uses angle brackets or no quotes
  what: "The include path is written `<…>` or without quotes."
  why: enigma-pack and Iris accept it, but glslang-based tools and editors do not, and unquoted paths swallow trailing text.
  example: "#include <lib/noise.glsl>"
  fix: Write the path in double quotes.
EP304:
  name: include-trailing-text
  severity: warning
  summary: Text after an include path
  what: Something (usually a comment) follows the closing quote of an `#include`.
  why: Iris strips only one leading and one trailing quote, so trailing text can end up in the path.
  example: '#include "/lib/a.glsl" // noise'
  fix: Put the comment on a line of its own.
EP305:
  name: option-never-used
  severity: warning
  summary: An option is never used
  what: A string option (`#define NAME VALUE // [..]`) is defined but its name appears nowhere else in the pack.
  why: It shows up on the options screen but changes nothing.
  example: "#define SSAO_SAMPLES 8 // [4 8 16]   (never used)"
  fix: Use it in code or in an `#if`, or remove it.
