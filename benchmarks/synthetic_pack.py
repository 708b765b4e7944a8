"""Generate a large synthetic Iris-layout pack: many programs over a deep, shared include tree.

The tree has ``depth`` levels of ``width`` headers; each header includes two headers of the level
below, every program includes a few top-level headers, and ``lib/common.glsl`` sits at the bottom so
touching it invalidates every program. Options are annotated ``#define``s so discovery has work.
"""

from __future__ import annotations

import argparse
import random
from pathlib import Path

FULLSCREEN = ["composite", "deferred", "prepare", "begin"]


def generate(root: Path, programs: int = 200, depth: int = 8, width: int = 12, seed: int = 1) -> Path:
    rng = random.Random(seed)
    sh = root / "shaders"
    (sh / "lib").mkdir(parents=True, exist_ok=True)
    (sh / "lib" / "common.glsl").write_text(
        "#ifndef COMMON_GLSL\n#define COMMON_GLSL\n#define QUALITY 2 // [1 2 3]\n#define FANCY // fancy path\n"
        + "".join(f"float common_{i}(float x) {{ return x * {i}.0 + 0.5; }}\n" for i in range(20))
        + "#endif\n"
    )
    for level in range(depth):
        for i in range(width):
            name = f"lib/l{level}_{i}.glsl"
            guard = f"L{level}_{i}_GLSL"
            lines = [f"#ifndef {guard}", f"#define {guard}"]
            if level == depth - 1:
                lines.append('#include "/lib/common.glsl"')
            else:
                for j in rng.sample(range(width), 2):
                    lines.append(f'#include "/lib/l{level + 1}_{j}.glsl"')
            lines.append("#ifdef FANCY")
            lines += [f"float f{level}_{i}_{k}(float x) {{ return common_{k % 20}(x) * {k + 1}.0; }}" for k in range(6)]
            lines.append("#else")
            lines.append(f"float f{level}_{i}_0(float x) {{ return x; }}")
            lines.append("#endif")
            lines.append(f"#if QUALITY > {level % 3}")
            lines.append(f"const float q{level}_{i} = {level}.{i};")
            lines.append("#endif")
            lines.append("#endif")
            (sh / name).write_text("\n".join(lines) + "\n")
    vsh = "#version 330 core\nin vec3 vaPosition;\nin vec2 vaUV0;\nout vec2 uv;\nvoid main() { uv = vaUV0; gl_Position = vec4(vaPosition * 2.0 - 1.0, 1.0); }\n"
    made = 0
    slot = 0
    while made < programs:
        group = FULLSCREEN[slot % len(FULLSCREEN)]
        n = slot // len(FULLSCREEN)
        if n >= 100:
            break
        name = group if n == 0 else f"{group}{n}"
        includes = "".join(f'#include "/lib/l0_{j}.glsl"\n' for j in rng.sample(range(width), 3))
        (sh / f"{name}.vsh").write_text(vsh)
        (sh / f"{name}.fsh").write_text(
            "#version 330 core\n" + includes + "uniform sampler2D colortex0;\nin vec2 uv;\n/* RENDERTARGETS: 0 */\n"
            "layout(location = 0) out vec4 c;\nvoid main() {\n    c = texture(colortex0, uv) * f0_0_0(1.0);\n}\n"
        )
        made += 2
        slot += 1
    (sh / "shaders.properties").write_text("profile.LOW = QUALITY=1 !FANCY\nprofile.HIGH = QUALITY=3\n")
    return root


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("out", type=Path)
    ap.add_argument("--programs", type=int, default=200, help="program files (vsh+fsh pairs count as 2)")
    ap.add_argument("--depth", type=int, default=8)
    ap.add_argument("--width", type=int, default=12)
    a = ap.parse_args()
    generate(a.out, a.programs, a.depth, a.width)
    print(a.out)
