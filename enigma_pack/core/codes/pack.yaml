EP101:
  name: unreadable-pack
  severity: error
  summary: The pack cannot be opened
  what: The path given is neither a folder nor a readable .zip archive, or the archive is corrupt.
  why: Nothing can be compiled without the pack's files.
  example: enigma-pack build missing-folder/ -o out
  fix: Point the command at the folder that holds `shaders/`, or at a .zip of it.
EP102:
  name: no-shaders-folder
  severity: error
  summary: The pack has no `shaders/` folder and no program files
  what: Neither a `shaders/` folder nor program files (`*.vsh`, `*.fsh`, `*.csh`) were found at the pack root.
  why: Both the Enigma and the Iris layouts keep every program under `shaders/`.
  example: "MyPack/composite.fsh   (should be MyPack/shaders/composite.fsh)"
  fix: Move the programs into `shaders/` (Iris layout) or `shaders/program/` (Enigma layout).
EP103:
  name: path-escapes-root
  severity: error
  summary: A file or link points outside the pack root
  what: A symlink, archive entry or referenced path resolves to a location outside the pack's `shaders/` folder.
  why: A pack is untrusted input; enigma-pack never reads a file outside the pack root.
  example: shaders/lib/evil.glsl -> /etc/passwd
  fix: Copy the file into the pack instead of linking to it.
EP104:
  name: file-too-large
  severity: error
  summary: A file of the pack exceeds the size limit
  what: A source, properties file or texture is larger than enigma-pack reads (64 MiB), or an archive declares too much data.
  why: Size bounds keep a hostile or corrupt pack from exhausting memory.
  example: shaders/textures/huge.png (2 GiB)
  fix: Shrink the file; shader sources and pack textures are far smaller than this in practice.
EP105:
  name: unreadable-file
  severity: error
  summary: A file of the pack cannot be read
  what: A file exists in the listing but reading it failed (a permission, or an entry that turned into something other than a regular file since the listing).
  why: The build needs every file it references.
  example: a file without read permission
  fix: Check the file's permissions and that it is a regular file.
EP106:
  name: bad-bundle-json
  severity: error
  summary: "`bundle.json` or `fallback_rule.json` is not valid JSON"
  what: A JSON metadata file of an Enigma ShaderBundle does not parse, or its top level is not an object.
  why: These files choose the include mode and fallback rules; a broken one would silently change the build.
  example: '{"name": "MyPack",}   # trailing comma'
  fix: Fix the JSON syntax at the reported line and column.
EP107:
  name: bad-dimension-mapping
  severity: warning
  summary: "`dimension.properties` maps a dimension to an unusable folder, or has an unknown key"
  what: A mapped dimension folder holds no program files, or a key is not `dimension.<folder>`.
  why: Iris logs an error and uses the base programs for that dimension (OptiFine disables shaders there).
  example: "dimension.world7 = minecraft:the_nether   (shaders/world7/ is empty)"
  fix: Add the programs to the folder or remove the mapping.
EP108:
  name: settings-only-pack
  severity: warning
  summary: The pack has settings but no program files
  what: The pack's `shaders/` folder holds a `shaders.properties` (and perhaps textures or `block.properties`) but no program files, so every pass resolves to the engine pack's program (the last layer of the fallback chain).
  why: Iris loads such a pack and renders it with its built-in programs; enigma-pack does the same, and says so because a pack without programs is more often a mistake (programs in the wrong folder) than a choice.
  example: |
    MyPack/shaders/shaders.properties   (no .vsh/.fsh files)
  fix: Add the programs the pack should override, or keep it as a settings-only pack and ignore the warning.
EP109:
  name: undecodable-file-name
  severity: warning
  summary: A file name in the pack is not valid UTF-8
  what: A file (or folder) of the pack has a name whose bytes are not UTF-8 (shown with `\xNN` escapes); it is left out of the pack.
  why: Programs, includes and properties name files in UTF-8 text, so nothing can refer to it, and a manifest (JSON) cannot hold its name; before, building such a pack failed with a traceback.
  example: |
    MyPack/shaders/caf\xe9.fsh   (Latin-1 bytes, not UTF-8)
  fix: Rename it with UTF-8 characters.
EP110:
  name: not-a-regular-file
  severity: warning
  summary: An entry of the pack is not a regular file (a FIFO, a device, a socket, a symlink loop, a folder named like a pack file)
  what: 'The pack holds something that is not a regular file where a file could be: a FIFO, a device node, a socket, a symlink that loops or points nowhere, or a folder whose name ends like a pack file (`composite.fsh/`, `shaders.properties/`). It is left out; an `#include` of it is EP201.'
  why: Reading a FIFO or a device never ends (or never stops returning data), and a folder named like a program is more often a mistake than a choice; enigma-pack never opens one and says which it found.
  example: |
    MyPack/shaders/lib/common.glsl   (a FIFO: mkfifo)
    MyPack/shaders/gbuffers_terrain.fsh/   (a folder)
  fix: Replace the entry with the regular file it is named for, or remove it.
