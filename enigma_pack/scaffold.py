"""`enigma-pack new NAME`: a small, valid Enigma ShaderBundle to start from.

The scaffold lints clean and renders: a G-buffer terrain program, a deferred lighting pass, a
composite with an annotated option and two profiles, and `final`. Everything else falls back to the
engine pack, which the manifest's `tried` lists show.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

_VSH_TERRAIN = """#version 330 core
#include "/include/core.glsl"

out vec2 uv;
out vec4 tint;
out vec2 light;
out vec3 normal;

void main() {
    uv = enigmaTexCoord();
    tint = vaColor;
    light = enigmaLightmapCoord();
    normal = enigmaViewNormal();
    gl_Position = enigmaClipPosition();
}
"""

_FSH_TERRAIN = """#version 330 core
#define ENIGMA_USE_GTEXTURE
#include "/include/core.glsl"

in vec2 uv;
in vec4 tint;
in vec2 light;
in vec3 normal;

/* RENDERTARGETS: 0,2 */
layout(location = 0) out vec4 albedo;
layout(location = 1) out vec4 data;

void main() {
    vec4 c = texture(gtexture, uv) * tint;
    if (c.a < alphaTestRef) discard;
    albedo = c;
    data = vec4(normal * 0.5 + 0.5, light.y);
}
"""

_FSH_DEFERRED = """#version 330 core
#define ENIGMA_USE_COLORTEX0
#define ENIGMA_USE_COLORTEX2
#define ENIGMA_USE_DEPTHTEX0
#include "/include/core.glsl"
#include "/include/settings.glsl"

in vec2 texcoord;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;

void main() {
    vec4 albedo = texture(colortex0, texcoord);
    if (texture(depthtex0, texcoord).r >= 1.0) {
        color = albedo;  // sky: keep it
        return;
    }
    vec4 data = texture(colortex2, texcoord);
    vec3 n = normalize(data.xyz * 2.0 - 1.0);
    vec3 l = normalize(shadowLightPosition);
    float diffuse = max(dot(n, l), 0.0);
    float sky = data.w;
    color = vec4(albedo.rgb * (AMBIENT + diffuse * sky), 1.0);
}
"""

_FSH_COMPOSITE = """#version 330 core
#define ENIGMA_USE_COLORTEX0
#include "/include/core.glsl"
#include "/include/settings.glsl"

in vec2 texcoord;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;

void main() {
    vec3 c = texture(colortex0, texcoord).rgb;
#ifdef VIGNETTE
    vec2 d = texcoord - 0.5;
    c *= 1.0 - VIGNETTE_STRENGTH * dot(d, d) * 2.0;
#endif
    color = vec4(c, 1.0);
}
"""

_SETTINGS = """#ifndef SETTINGS_GLSL
#define SETTINGS_GLSL
// Options: annotated defines show up on the options screen; profiles in shaders.properties set them.
#define VIGNETTE // Darken the corners of the image
#define VIGNETTE_STRENGTH 0.35 // [0.0 0.15 0.35 0.6]
#define AMBIENT 0.35 // [0.2 0.35 0.5]
#endif
"""

_PROPERTIES = """# {name}: pack settings. Profiles select option values; blend/flip/texture keys configure passes.
profile.LOW = !VIGNETTE AMBIENT=0.5
profile.HIGH = VIGNETTE VIGNETTE_STRENGTH=0.35
"""


_CHECK = """# enigma-check.yaml: what `enigma-pack check .` renders and compares with goldens/.
# Write the goldens once with `enigma-pack check . --update-goldens` and commit them.
scenes: [default, sunset]
profiles: [LOW, HIGH]
size: [160, 90]
goldens: goldens
tolerance: {mean: 1.5, pixel: 24, share: 0.01}
"""

#: The Action the scaffold's workflow uses: this repository's `action.yml` (installs enigma-pack
#: from the action's own checkout, so it needs no package index).
ACTION_REF = "enigma-pack/enigma-pack@main"

_WORKFLOW = """# A CI gate for this pack: lint through Mesa's software GL driver (SARIF to code scanning), render
# the scenes of enigma-check.yaml and compare them with goldens/ (commit those after
# `enigma-pack check . --update-goldens`). The report is kept as an artifact.
name: shaders
on: [push, pull_request]
permissions:
  contents: read
  security-events: write   # the lint SARIF
jobs:
  check:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: """ + ACTION_REF + """
        with:
          pack: .
          # A large grid: a matrix of shards, then a job that runs `enigma-pack check . --merge DIR …`
          # over the downloaded `enigma-check-*` artifacts.
          # shard: ${{ matrix.shard }}/4
"""


def scaffold(dest: Path, name: str) -> list[Path]:
    """Write the scaffold into ``dest`` (which must not exist or be empty); return the files written."""
    if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_. -]{0,63}", name):
        raise ValueError(f"`{name}` is not a pack name (letters, digits, `_`, `-`, `.`, spaces)")
    if dest.exists() and any(dest.iterdir()):
        raise FileExistsError(f"`{dest}` exists and is not empty")
    files = {
        "shaders/bundle.json": json.dumps({"name": name, "version": "0.1.0", "include_mode": "once"}, indent=2) + "\n",
        "shaders/shaders.properties": _PROPERTIES.format(name=name),
        "shaders/include/settings.glsl": _SETTINGS,
        "shaders/program/gbuffers_terrain.vsh": _VSH_TERRAIN,
        "shaders/program/gbuffers_terrain.fsh": _FSH_TERRAIN,
        "shaders/program/deferred.fsh": _FSH_DEFERRED,
        "shaders/program/composite.fsh": _FSH_COMPOSITE,
        "enigma-check.yaml": _CHECK,
        ".github/workflows/shaders.yml": _WORKFLOW,
        "README.md": f"# {name}\n\nAn Enigma ShaderBundle. `enigma-pack lint .` checks it, `enigma-pack render .` previews it,\n"
                     "`enigma-pack check .` gates it against `goldens/` (run it once with `--update-goldens`;\n"
                     "`.github/workflows/shaders.yml` runs it in CI).\n",
    }
    written = []
    for rel, text in files.items():
        p = dest / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
        written.append(p)
    return written
