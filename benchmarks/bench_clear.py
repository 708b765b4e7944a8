"""Clear benchmark: milliseconds to clear one texture three ways, per format and size. Prints a table;
asserts nothing.

    python3 benchmarks/bench_clear.py [--size 1920x1080 --size 2048x2048] [--repeat 20]

The runtime clears every target with ``clear`` set at the start of each frame (main and alt sides,
as Iris does). On the H100 the `clear` pass measured 2–15 ms at 1080p, more than the deferred
lighting, so this compares the ways a texture can be cleared:

* ``fbo.clear``: moderngl's framebuffer clear (``glClear`` on an FBO with the texture attached) —
  what the runtime does;
* ``glClearTexImage`` (GL 4.4): clears the texture's storage without a framebuffer;
* ``compute``: a compute shader writing the colour with ``imageStore`` (8×8 work groups).

Each is timed with GL timer queries on a GPU and with ``glFinish`` plus wall time on a CPU rasteriser
(the method `bench_render.py` picks). GB/s counts the bytes written.
"""

from __future__ import annotations

import ctypes
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_render import _import_paths  # noqa: E402

_import_paths()

import click  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

FORMATS = {  # name: (components, dtype, bytes per texel, GL internal format, GL format, GL type, image format)
    "RGBA8": (4, "f1", 4, 0x8058, 0x1908, 0x1401, "rgba8"),
    "RGBA16F": (4, "f2", 8, 0x881A, 0x1908, 0x140B, "rgba16f"),
    "RG16F": (2, "f2", 4, 0x822F, 0x8227, 0x140B, "rg16f"),
    "RGBA32F": (4, "f4", 16, 0x8814, 0x1908, 0x1406, "rgba32f"),
}

_CS = """#version 430
layout(local_size_x = 8, local_size_y = 8) in;
layout({fmt}, binding = 0) writeonly uniform image2D target;
uniform vec4 value;
void main() {{
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (all(lessThan(p, imageSize(target)))) {{
        imageStore(target, p, value);
    }}
}}
"""


def _loader():
    from enigma_runtime.context import proc_address_loader

    return proc_address_loader()


def _size(text: str) -> tuple[int, int]:
    w, h = text.lower().split("x")
    return int(w), int(h)


@click.command()
@click.option("--size", "sizes", multiple=True, default=("1920x1080", "2048x2048"), show_default=True)
@click.option("--repeat", type=click.IntRange(1, 1000), default=20, show_default=True, help="Clears per measurement.")
@click.option("--method", type=click.Choice(["auto", "query", "sync"]), default="auto", show_default=True)
def main(sizes, repeat, method) -> None:
    import moderngl

    from enigma_runtime.context import create_context
    from enigma_runtime.debug import timing_method_for

    ctx = create_context()
    if method == "auto":
        method = timing_method_for(ctx)
    loader = _loader()
    clear_tex = None
    if loader is not None and loader("glClearTexImage"):
        clear_tex = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_int, ctypes.c_uint, ctypes.c_uint,
                                     ctypes.c_void_p)(loader("glClearTexImage"))
    query = ctx.query(time=True) if method == "query" else None

    def timed(fn) -> float:
        fn()  # warm-up: first use allocates
        ctx.finish()
        samples = []
        for _ in range(5):
            if query is not None:
                with query:
                    for _ in range(repeat):
                        fn()
                samples.append(query.elapsed / 1e6 / repeat)
            else:
                ctx.finish()
                start = time.perf_counter()
                for _ in range(repeat):
                    fn()
                ctx.finish()
                samples.append((time.perf_counter() - start) * 1e3 / repeat)
        return statistics.median(samples)

    table = Table(title=f"ms per clear of one texture ({ctx.info['GL_RENDERER']}; {method}; median of 5 × {repeat})")
    for col in ("size", "format", "fbo.clear", "glClearTexImage", "compute imageStore", "best GB/s"):
        table.add_column(col, justify="right" if col not in ("size", "format") else "left")
    for text in sizes:
        w, h = _size(text)
        for name, (comps, dtype, bpt, _ifmt, gl_format, gl_type, img_fmt) in FORMATS.items():
            tex = ctx.texture((w, h), comps, dtype=dtype)
            fbo = ctx.framebuffer(color_attachments=[tex])
            row = []
            row.append(timed(lambda: fbo.clear(0.25, 0.5, 0.75, 1.0)))
            if clear_tex is not None:
                value = (ctypes.c_float * 4)(0.25, 0.5, 0.75, 1.0)
                row.append(timed(lambda: clear_tex(tex.glo, 0, gl_format, 0x1406, ctypes.cast(value, ctypes.c_void_p))))
            else:
                row.append(None)
            try:
                prog = ctx.compute_shader(_CS.format(fmt=img_fmt))
                prog["value"].value = (0.25, 0.5, 0.75, 1.0)

                def dispatch():
                    tex.bind_to_image(0, read=False, write=True)
                    prog.run((w + 7) // 8, (h + 7) // 8, 1)

                row.append(timed(dispatch))
                prog.release()
            except moderngl.Error:
                row.append(None)
            best = min(v for v in row if v is not None)
            gbs = w * h * bpt / (best / 1e3) / 1e9
            table.add_row(f"{w}x{h}", name, *[f"{v:.3f}" if v is not None else "-" for v in row], f"{gbs:.0f}")
            fbo.release()
            tex.release()
        # Depth (24-bit, as the runtime's depth targets): no image format, so no compute row.
        depth = ctx.depth_texture((w, h))
        dfbo = ctx.framebuffer(depth_attachment=depth)
        row = [timed(lambda: dfbo.clear(depth=1.0))]
        if clear_tex is not None:
            one = ctypes.c_float(1.0)
            row.append(timed(lambda: clear_tex(depth.glo, 0, 0x1902, 0x1406, ctypes.cast(ctypes.byref(one), ctypes.c_void_p))))
        else:
            row.append(None)
        best = min(v for v in row if v is not None)
        table.add_row(f"{w}x{h}", "DEPTH24", *[f"{v:.3f}" if v is not None else "-" for v in row], "-",
                      f"{w * h * 4 / (best / 1e3) / 1e9:.0f}")
        dfbo.release()
        depth.release()
    Console().print(table)


if __name__ == "__main__":
    main()
