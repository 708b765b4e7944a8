"""Capture real driver info logs for the log-parser fixtures (run on each driver you can reach).

    python benchmarks/capture_driver_logs.py OUT.json

Compiles a set of broken (and warning-producing) shaders through `enigma_pack.lint.driver.Driver` and
writes every raw compile and link log, with the shader and the driver identity, as JSON. The fixtures
under tests/fixtures/driver_logs/ are made from such captures.
"""

from __future__ import annotations

import json
import sys

VS = "#version 330 core\nin vec3 vaPosition;\nvoid main() { gl_Position = vec4(vaPosition, 1.0); }\n"
CASES = {
    "undeclared": {"fragment": "#version 330 core\nout vec4 c;\nvoid main() {\n    c = vec4(undefinedThing);\n}\n"},
    "syntax": {"fragment": "#version 330 core\nout vec4 c;\nvoid main() {\n    c = vec4(1.0)\n}\n"},
    "type_mismatch": {"fragment": "#version 330 core\nout vec4 c;\nvoid main() {\n    vec3 v = vec2(1.0);\n    c = vec4(v, 1.0);\n}\n"},
    "implicit_cast_110": {"fragment": "#version 110\nvoid main() {\n    float f = 1;\n    gl_FragColor = vec4(f);\n}\n"},
    "reserved_sample": {"fragment": "#version 400 core\nout vec4 c;\nvoid main() {\n    float sample = 1.0;\n    c = vec4(sample);\n}\n"},
    "preprocessor_error": {"fragment": "#version 330 core\n#error custom failure\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"},
    "extension_middle": {"fragment": "#version 330 core\nout vec4 c;\n#extension GL_ARB_shader_texture_lod : enable\nvoid main() { c = vec4(1.0); }\n"},
    "unused_variable_warning": {"fragment": "#version 330 core\nout vec4 c;\nvoid main() {\n    float unused;\n    c = vec4(unused);\n}\n"},
    "link_varying_mismatch": {
        "vertex": "#version 330 core\nin vec3 vaPosition;\nout vec2 uvA;\nvoid main() { uvA = vec2(0.0); gl_Position = vec4(vaPosition, 1.0); }\n",
        "fragment": "#version 330 core\nin vec3 uvA;\nout vec4 c;\nvoid main() { c = vec4(uvA, 1.0); }\n",
    },
    "link_no_main": {"fragment": "#version 330 core\nout vec4 c;\nvoid notMain() { c = vec4(1.0); }\n"},
}


def main() -> None:
    from enigma_pack.lint.driver import Driver

    out = {}
    with Driver(compat=True) as drv:
        out["driver"] = drv.info.to_json()
        for name, stages in CASES.items():
            stages = {"vertex": VS, **stages}
            res = drv.compile_program(stages)
            out[name] = {
                "sources": stages,
                "stages": [{"stage": s.stage, "ok": s.ok, "log": s.log} for s in res.stages],
                "link_log": res.link_log,
                "ok": res.ok,
            }
    text = json.dumps(out, indent=2)
    if len(sys.argv) > 1:
        open(sys.argv[1], "w").write(text)
    print(text[:6000])


if __name__ == "__main__":
    main()
