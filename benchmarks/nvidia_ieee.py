"""What a driver gives for IEEE edge cases a pack can hit: fract/floor/mix of inf and NaN.

Run on any GL 4.3 driver (`python3 benchmarks/nvidia_ieee.py`); prints one line per expression, the
value a compute shader computed from a uniform the compiler cannot fold. Used to decide whether a NaN
found in a pack's target under llvmpipe would be one under NVIDIA's driver too.
"""
import struct

import moderngl

EXPRESSIONS = [
    "fract(big / zero)", "floor(big / zero)", "fract(-big / zero)", "(big / zero) - (big / zero)",
    "clamp(zero / zero, 0.0, 1.0)", "max(zero / zero, 0.0)", "min(zero / zero, 1.0)",
    "mix(1.0, zero / zero, 0.0)", "float(isnan(zero / zero))", "sqrt(-big)", "inversesqrt(zero)",
    "pow(-big, 0.5)", "normalize(vec3(zero)).x", "atan(zero, zero)", "log(zero)",
]


def main() -> None:
    ctx = moderngl.create_standalone_context(require=430, backend="egl")
    body = "\n".join(f"    r[{i}] = {e};" for i, e in enumerate(EXPRESSIONS))
    src = f"""#version 430
layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer Out {{ float r[]; }};
uniform float zero;
uniform float big;
void main() {{
{body}
}}
"""
    prog = ctx.compute_shader(src)
    prog["zero"].value = 0.0
    prog["big"].value = 1.0
    buf = ctx.buffer(reserve=4 * len(EXPRESSIONS))
    buf.bind_to_storage_buffer(0)
    prog.run(1)
    values = struct.unpack(f"{len(EXPRESSIONS)}f", buf.read())
    print(ctx.info["GL_RENDERER"], "|", ctx.info["GL_VERSION"])
    for e, v in zip(EXPRESSIONS, values):
        print(f"{e:32s} = {v!r}")


if __name__ == "__main__":
    main()
