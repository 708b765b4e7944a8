"""`enigma-pack new NAME`: a small, valid pack to start from, in either layout.

``--layout enigma`` (the default) writes an Enigma ShaderBundle: a G-buffer terrain program, a
deferred lighting pass, a composite with an annotated option and two profiles; everything else
falls back to the engine pack, which the manifest's `tried` lists show. ``--layout iris`` writes an
Iris/OptiFine pack that runs in Iris as it is: programs at the `shaders/` root in the
compatibility profile (`ftransform`, `gl_MultiTexCoord0`), each with its own `.vsh`, the shared
code in `shaders/program/*.glsl` and `shaders/lib/settings.glsl`, options on a screen with
sliders, two profiles, and `world-1/` (Nether) and `world1/` (End) program sets whose stubs
include the same bodies with a dimension define. Both lint clean, render and pass `check`.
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


#: ``new --layout`` values.
LAYOUTS = ("enigma", "iris")


def scaffold(dest: Path, name: str, layout: str = "enigma") -> list[Path]:
    """Write the scaffold of ``layout`` (:data:`LAYOUTS`) into ``dest`` (which must not exist or be
    empty); return the files written."""
    if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_. -]{0,63}", name):
        raise ValueError(f"`{name}` is not a pack name (letters, digits, `_`, `-`, `.`, spaces)")
    if layout not in LAYOUTS:
        raise ValueError(f"`{layout}` is not a layout ({', '.join(LAYOUTS)})")
    if dest.exists() and any(dest.iterdir()):
        raise FileExistsError(f"`{dest}` exists and is not empty")
    files = _iris_files(name) if layout == "iris" else _enigma_files(name)
    written = []
    for rel, text in files.items():
        p = dest / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
        written.append(p)
    return written


def _enigma_files(name: str) -> dict[str, str]:
    return {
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


# -- the Iris / OptiFine layout ---------------------------------------------------------------------

_IRIS_PASS_VSH = """#version 330 compatibility
// A fullscreen pass: the quad Iris draws, its screen coordinate passed on.
out vec2 texcoord;

void main() {
    gl_Position = ftransform();
    texcoord = (gl_TextureMatrix[0] * gl_MultiTexCoord0).xy;
}
"""

_IRIS_TERRAIN_VSH = """#version 330 compatibility
out vec2 texcoord;
out vec2 lmcoord;
out vec4 glcolor;
out vec3 normal;

void main() {
    gl_Position = ftransform();
    texcoord = (gl_TextureMatrix[0] * gl_MultiTexCoord0).xy;
    // Light levels 0..1 (block, sky) from the lightmap coordinate.
    lmcoord = clamp((gl_TextureMatrix[1] * gl_MultiTexCoord1).xy * 1.0323 - 0.0323 / 2.0, 0.0, 1.0);
    glcolor = gl_Color;
    normal = normalize(gl_NormalMatrix * gl_Normal);
}
"""

_IRIS_TERRAIN_FSH = """#version 330 compatibility
uniform sampler2D gtexture;
uniform float alphaTestRef;

in vec2 texcoord;
in vec2 lmcoord;
in vec4 glcolor;
in vec3 normal;

/* RENDERTARGETS: 0,2 */
layout(location = 0) out vec4 albedo;
layout(location = 1) out vec4 data;

void main() {
    vec4 c = texture(gtexture, texcoord) * glcolor;
    if (c.a < alphaTestRef) discard;
    albedo = c;
    data = vec4(normal * 0.5 + 0.5, lmcoord.y);
}
"""

_IRIS_DEFERRED_FSH = """#version 330 compatibility
#include "/lib/settings.glsl"

uniform sampler2D colortex0;
uniform sampler2D colortex2;
uniform sampler2D depthtex0;
uniform vec3 shadowLightPosition;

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
    color = vec4(albedo.rgb * (AMBIENT + diffuse * data.w), 1.0);
}
"""

# The composite's body, shared by the overworld, the Nether and the End versions.
_IRIS_COMPOSITE_BODY = """#version 330 compatibility
// composite.fsh.glsl: vignette and a per-dimension tint, included by composite.fsh of every dimension.
#include "/lib/settings.glsl"

uniform sampler2D colortex0;

in vec2 texcoord;

/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 color;

void main() {
    vec3 c = texture(colortex0, texcoord).rgb;
#ifdef VIGNETTE
    vec2 d = texcoord - 0.5;
    c *= 1.0 - VIGNETTE_STRENGTH * dot(d, d) * 2.0;
#endif
#if defined DIMENSION_NETHER
    c *= vec3(1.0, 0.8, 0.7);
#elif defined DIMENSION_END
    c *= vec3(0.85, 0.8, 1.0);
#endif
    color = vec4(c, 1.0);
}
"""

_IRIS_FINAL_FSH = """#version 330 compatibility
uniform sampler2D colortex0;

in vec2 texcoord;

layout(location = 0) out vec4 color;

void main() {
    color = vec4(texture(colortex0, texcoord).rgb, 1.0);
}
"""

_IRIS_SETTINGS = """// settings.glsl: every option of the pack, in one place. Iris shows the annotated defines on the
// options screen (shaders.properties lays it out); profiles set them.
#ifndef SETTINGS_GLSL
#define SETTINGS_GLSL
#define VIGNETTE // Darken the corners of the image
#define VIGNETTE_STRENGTH 0.35 // How dark the corners get [0.0 0.15 0.35 0.6]
#define AMBIENT 0.35 // Light in the shade [0.2 0.35 0.5]
#endif
"""

_IRIS_PROPERTIES = """# {name}: pack settings (Iris / OptiFine). Profiles select option values; the screen lays the
# options out, sliders show value lists as sliders.
profile.LOW = !VIGNETTE AMBIENT=0.5
profile.HIGH = VIGNETTE VIGNETTE_STRENGTH=0.35
screen = <profile> <empty> VIGNETTE VIGNETTE_STRENGTH AMBIENT
sliders = VIGNETTE_STRENGTH AMBIENT
"""


def _iris_files(name: str) -> dict[str, str]:
    # Every program's body lives in shaders/program/; each dimension's folder (the overworld at
    # the shaders/ root, the Nether in world-1/, the End in world1/) holds a two-line stub per
    # program: Iris takes a dimension's whole program set from its own folder.
    bodies = {
        "gbuffers_terrain.vsh": _IRIS_TERRAIN_VSH, "gbuffers_terrain.fsh": _IRIS_TERRAIN_FSH,
        "deferred.vsh": _IRIS_PASS_VSH, "deferred.fsh": _IRIS_DEFERRED_FSH,
        "composite.vsh": _IRIS_PASS_VSH, "composite.fsh": _IRIS_COMPOSITE_BODY,
        "final.vsh": _IRIS_PASS_VSH, "final.fsh": _IRIS_FINAL_FSH,
    }
    files = {
        "shaders/shaders.properties": _IRIS_PROPERTIES.format(name=name),
        "shaders/lib/settings.glsl": _IRIS_SETTINGS,
        "enigma-check.yaml": _CHECK,
        ".github/workflows/shaders.yml": _WORKFLOW,
        "README.md": f"# {name}\n\nAn Iris/OptiFine shader pack (zip the folder, or drop it in `shaderpacks/`).\n"
                     "`enigma-pack lint .` checks it, `enigma-pack render .` previews it (`enigma-pack build . -o out\n"
                     "--dimension nether` builds `world-1/`), `enigma-pack check .` gates it against `goldens/`\n"
                     "(run it once with `--update-goldens`; `.github/workflows/shaders.yml` runs it in CI).\n",
    }
    for stage_file, body in bodies.items():
        program, ext = stage_file.rsplit(".", 1)
        # The #version line must come first, so the body files start after it.
        files[f"shaders/program/{program}.{ext}.glsl"] = body.split("\n", 1)[1]
    for folder, define in (("", None), ("world-1/", "DIMENSION_NETHER"), ("world1/", "DIMENSION_END")):
        for stage_file in bodies:
            program, ext = stage_file.rsplit(".", 1)
            head = "#version 330 compatibility\n" + (f"#define {define}\n" if define else "")
            files[f"shaders/{folder}{stage_file}"] = head + f'#include "/program/{program}.{ext}.glsl"\n'
    return files
