EP220:
  name: option-ambiguous
  severity: warning
  summary: An option is defined with different defaults
  what: The same option name is declared in several places (or files) and the declarations disagree on the default value, e.g. `#define VSH` in one file and `//#define VSH` in another.
  why: Iris cannot tell which default is meant, so it drops the option from the option screen; enigma-pack does the same and keeps it dropped even if further declarations follow.
  example: |
    gbuffers_basic.vsh:  #define VSH
    gbuffers_basic.fsh:  //#define VSH
  fix: Give the option the same default everywhere (usually by declaring it once in a shared header), or use two different names.
EP221:
  name: option-define-malformed
  severity: info
  summary: A `#define` line looks like an option but is not one
  what: A `#define` or `//#define` line is not followed by a name, has no whitespace after `#define`, or carries a value and an allowed-values list while being commented out.
  why: Options are recognised line by line from a fixed shape; a line that misses it is silently ignored by Iris, so the option never appears.
  example: "//#define  // not really a valid define"
  fix: Write `#define NAME`, `//#define NAME` (boolean) or `#define NAME VALUE // [A B C]` (value option, never commented out).
EP222:
  name: option-values-unclosed
  severity: warning
  summary: An allowed-values list has no closing `]`
  what: The comment of a value `#define` or a configurable `const` opens an allowed-values list with `[` but never closes it.
  why: Without a complete `[...]` list the line is not an option at all, although it clearly was meant to be one.
  example: "const int noiseTextureResolution = 512; // Default noise texture size ["
  fix: Close the list, e.g. `// Default noise texture size [256 512 1024]`.
EP223:
  name: option-value-not-token
  severity: warning
  summary: An annotated option's value is not a single word or number
  what: A `#define` or `const` line has an allowed-values list, but the value before the comment is an expression, a call or several tokens.
  why: Iris reads exactly one word or number as the value; anything else makes the line an ordinary macro or const, so the option is missing from the menu.
  example: "#define SUN_SIZE 2.0 * PI // [1.0 2.0]"
  fix: Put a single word or number before `//` and move the expression into the code that uses the option.
EP224:
  name: option-const-not-configurable
  severity: info
  summary: A `const` with an allowed-values list cannot be an option
  what: The const is not of type `int`, `float` or `bool`, or its name is not one of the configurable consts (`shadowMapResolution`, `shadowDistance`, `sunPathRotation`, `ambientOcclusionLevel`, …).
  why: Iris only turns the configurable const names into options; for any other const the `[...]` list does nothing.
  example: "const float cloudHeight = 128.0; // [64.0 128.0 256.0]"
  fix: Use a value `#define` (`#define CLOUD_HEIGHT 128.0 // [64.0 128.0 256.0]`) and use the macro in the const.
EP225:
  name: option-const-bool-value
  severity: warning
  summary: A configurable `const bool` has a value other than `true`/`false`
  what: A `const bool` with a configurable name is set to something other than the literal `true` or `false`.
  why: Iris only makes a boolean const option from a literal `true`/`false`; the line is ignored otherwise.
  example: "const bool generateShadowMipmap = 1;"
  fix: Write `true` or `false`.
EP226:
  name: option-unreferenced
  severity: info
  summary: A boolean `#define` toggle is not tested with a bare `#ifdef`
  what: A line like `//#define BLOOM // Enables bloom` looks like an option, but no file of the pack contains `#ifdef BLOOM` or `#ifndef BLOOM` with nothing after the name; it is only tested with `#if defined(BLOOM)` or an `#ifdef` followed by a comment.
  why: Iris (like OptiFine) only offers a boolean `#define` as an option when a bare `#ifdef`/`#ifndef` of it exists somewhere in the pack; `#if defined(...)` does not count.
  example: |
    //#define BLOOM // Enables bloom
    #if defined(BLOOM)
  fix: Test it with a bare `#ifdef BLOOM` line (move any comment to its own line).
EP227:
  name: option-bool-numeric
  severity: warning
  summary: A boolean option is given `1` or `0`
  what: A profile token or an explicit value sets a boolean option to `1` or `0`.
  why: enigma-pack reads `1`/`0` as true/false, but Iris only accepts `true` and `false` and would ignore the value.
  example: "enigma-pack build PACK -D SHADOWS=0"
  fix: Write `true` or `false`.
EP228:
  name: option-bool-invalid
  severity: error
  summary: A boolean option is given a non-boolean value
  what: An explicit value (`-D NAME=VALUE`, `shaderbundle.yml`) for a boolean option is not `true`, `false`, `1` or `0`.
  why: There is no way to read the value; the option keeps its profile or default value.
  example: "enigma-pack build PACK -D SHADOWS=maybe"
  fix: Use `true` or `false`.
EP229:
  name: option-value-not-allowed
  severity: warning
  summary: A value is not in the option's allowed-values list
  what: A profile or an explicit value sets a value option to something its `[...]` list does not contain.
  why: Iris applies such values unchecked (only its option screen restricts them), so the value still takes effect; but the pack author never tested it.
  example: "#define GODRAYS 32 // [16 32 64 128]   with   -D GODRAYS=48"
  fix: Use one of the listed values, or add the value to the list.
EP230:
  name: option-unknown
  severity: error
  summary: A value is given for an option the pack does not have
  what: An explicit value (`-D NAME=VALUE`, `shaderbundle.yml`) names no discovered option; a name whose declarations disagree on the default is no option either.
  why: The value would silently do nothing, which is almost always a typo.
  example: "enigma-pack build PACK -D SHADOW=false   (the option is SHADOWS)"
  fix: Use an option name the pack declares; `enigma-pack lint` lists the discovered options.
EP231:
  name: profile-unknown
  severity: error
  summary: The profile asked for does not exist
  what: The selected profile is not defined by any `profile.NAME=` line of `shaders.properties`.
  why: Without the profile the build would silently use the defaults.
  example: "enigma-pack build PACK --profile HGIH"
  fix: Use one of the profiles the pack defines.
EP232:
  name: profile-cycle
  severity: error
  summary: Profiles inherit from each other in a cycle
  what: Following `profile.OTHER` tokens leads back to a profile already being expanded (or the nesting is deeper than 256 levels).
  why: The profile's values cannot be computed; Iris refuses the profile set. enigma-pack skips the inheritance that closes the cycle.
  example: |
    profile.LOW=profile.HIGH SHADOWS=false
    profile.HIGH=profile.LOW
  fix: Remove one of the `profile.` tokens of the cycle.
EP233:
  name: profile-option-unknown
  severity: warning
  summary: A profile sets an option the pack does not have
  what: A token of a `profile.NAME=` line names no discovered option.
  why: Iris ignores the token, so the profile does less than its author intended; usually a typo or a removed option.
  example: "profile.LOW=!SHADOW   (the option is SHADOWS)"
  fix: Use an option name the pack declares, or remove the token.
EP234:
  name: profile-parent-unknown
  severity: error
  summary: A profile inherits a profile that does not exist
  what: A `profile.OTHER` token names a profile no `profile.OTHER=` line defines.
  why: Iris refuses the whole profile set when a parent is missing.
  example: "profile.HIGH=profile.MEDUIM SHADOWS=true"
  fix: Fix the name, or define the missing profile.
EP235:
  name: profile-bool-invalid
  severity: warning
  summary: A profile gives a boolean option a non-boolean value
  what: A profile token `NAME=VALUE` or `NAME:VALUE` sets a boolean option to something other than `true`, `false`, `1` or `0`.
  why: Iris ignores values it cannot read as a boolean; the token has no effect.
  example: "profile.LOW=SHADOWS=off"
  fix: Write `NAME=false` or `!NAME`.
EP236:
  name: profile-not-boolean
  severity: warning
  summary: A profile uses boolean syntax for a value option
  what: A bare `NAME` or `!NAME` token names a value option (one with an allowed-values list).
  why: Bare and `!` tokens only switch boolean options; the token has no effect.
  example: "profile.LOW=!GODRAYS   (GODRAYS has the values [16 32 64])"
  fix: Write `NAME=VALUE`, e.g. `GODRAYS=16`.
EP237:
  name: profile-name-empty
  severity: warning
  summary: A `profile.` key has no profile name
  what: The key is exactly `profile.`, with nothing after the dot.
  why: A profile needs a name to be selected or inherited; the line is ignored.
  example: "profile.=SHADOWS=false"
  fix: Name the profile, e.g. `profile.LOW=SHADOWS=false`.
