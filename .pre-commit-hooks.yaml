# pre-commit hooks of enigma-pack (https://pre-commit.com): in a pack's repository,
#
#   repos:
#     - repo: <this repository>
#       rev: <a tag>
#       hooks:
#         - id: enigma-pack-lint          # fast: properties, includes, options, pack rules
#         - id: enigma-pack-lint-driver   # also compiles every program through the GL driver
#
# Both lint the whole pack (a header edit affects every program that includes it), so they take
# no file names; they run when a shader, an include or a properties file is staged.
- id: enigma-pack-lint
  name: enigma-pack lint
  description: Lint the shader pack without the GL driver (seconds; no GL needed).
  entry: enigma-pack lint --no-driver --format concise
  args: [.]
  language: python
  pass_filenames: false
  files: \.(fsh|vsh|gsh|csh|tcs|tes|glsl|properties|json|ya?ml)$
- id: enigma-pack-lint-driver
  name: enigma-pack lint (GL driver)
  description: Lint the shader pack and compile every program through the GL driver (needs Mesa's EGL).
  entry: enigma-pack lint --format concise
  args: [.]
  language: python
  pass_filenames: false
  files: \.(fsh|vsh|gsh|csh|tcs|tes|glsl|properties|json|ya?ml)$
