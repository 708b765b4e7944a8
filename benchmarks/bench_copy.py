"""Copy bandwidth: which way of copying one texture into another is fastest on this driver, and why a
single copy looks slow. Prints tables; asserts nothing.

    python3 benchmarks/bench_copy.py [--size 1920x1080 --size 3840x2160] [--format RGBA16F …]

Four paths copy a whole texture (the runtime's snapshots: depth/colour history, flips):

* ``blit``: ``glBlitFramebuffer`` between two framebuffers (moderngl ``copy_framebuffer``);
* ``glCopyImageSubData`` (GL 4.3): texture to texture, no framebuffer;
* ``fragment``: a fullscreen triangle whose fragment shader ``texelFetch``-es the source;
* ``compute``: a compute shader, 8×8 groups, ``texelFetch`` in, ``imageStore`` out.

Each path is timed three ways, so a fixed cost per operation shows apart from bandwidth:
``1×`` one copy inside one timer query (what a per-pass timer sees), ``batch`` N copies inside one
query divided by N, and after ``--spin`` seconds of heavy compute first (a GPU that idles between
tiny jobs may sit at low clocks). GB/s counts the bytes read plus the bytes written. On a CPU
rasteriser the timer is ``glFinish`` + wall time.
"""

from __future__ import annotations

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

FORMATS = {  # name: (components, dtype, bytes per texel, image format)
    "RGBA8": (4, "f1", 4, "rgba8"),
    "RGBA16F": (4, "f2", 8, "rgba16f"),
    "RGBA32F": (4, "f4", 16, "rgba32f"),
    "R32F": (1, "f4", 4, "r32f"),
}

_VS = """#version 330 core
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
"""
_FS = """#version 330 core
uniform sampler2D src;
out vec4 color;
void main() { color = texelFetch(src, ivec2(gl_FragCoord.xy), 0); }
"""
_CS = """#version 430
layout(local_size_x = 8, local_size_y = 8) in;
layout({fmt}, binding = 0) writeonly uniform image2D dst;
uniform sampler2D src;
void main() {{
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (all(lessThan(p, imageSize(dst)))) {{
        imageStore(dst, p, texelFetch(src, p, 0));
    }}
}}
"""
_SPIN = """#version 430
layout(local_size_x = 256) in;
layout(std430, binding = 0) buffer B { float v[]; };
void main() {
    float x = v[gl_GlobalInvocationID.x];
    for (int i = 0; i < 4096; i++) { x = x * 1.000001 + 0.5; }
    v[gl_GlobalInvocationID.x] = x;
}
"""


def _size(text: str) -> tuple[int, int]:
    w, h = text.lower().split("x")
    return int(w), int(h)


@click.command()
@click.option("--size", "sizes", multiple=True, default=("1920x1080", "3840x2160"), show_default=True)
@click.option("--format", "formats", multiple=True, type=click.Choice(list(FORMATS)),
              default=("RGBA8", "RGBA16F", "RGBA32F"), show_default=True)
@click.option("--batch", type=click.IntRange(2, 1000), default=20, show_default=True, help="Copies per batched query.")
@click.option("--spin", type=float, default=1.0, show_default=True, help="Seconds of compute before the warm rows.")
@click.option("--method", type=click.Choice(["auto", "query", "sync"]), default="auto", show_default=True)
def main(sizes, formats, batch, spin, method) -> None:
    import moderngl

    from enigma_runtime.context import ImageCopy, create_context
    from enigma_runtime.debug import timing_method_for

    ctx = create_context()
    if method == "auto":
        method = timing_method_for(ctx)
    query = ctx.query(time=True) if method == "query" else None
    image_copy = ImageCopy()
    fragment = ctx.program(vertex_shader=_VS, fragment_shader=_FS)
    vao = ctx.vertex_array(fragment, [])

    def timed(fn, n: int) -> float:
        fn()
        ctx.finish()
        samples = []
        for _ in range(5):
            if query is not None:
                with query:
                    for _ in range(n):
                        fn()
                samples.append(query.elapsed / 1e6 / n)
            else:
                ctx.finish()
                start = time.perf_counter()
                for _ in range(n):
                    fn()
                ctx.finish()
                samples.append((time.perf_counter() - start) * 1e3 / n)
        return statistics.median(samples)

    def spin_gpu() -> None:
        if spin <= 0:
            return
        try:
            prog = ctx.compute_shader(_SPIN)
        except moderngl.Error:
            return
        buf = ctx.buffer(reserve=4 * 256 * 4096)
        buf.bind_to_storage_buffer(0)
        end = time.perf_counter() + spin
        while time.perf_counter() < end:
            prog.run(4096, 1, 1)
            ctx.finish()
        buf.release()
        prog.release()

    renderer = ctx.info["GL_RENDERER"]
    rows = []
    for warm in (False, True):
        if warm:
            spin_gpu()
        for text in sizes:
            w, h = _size(text)
            for name in formats:
                comps, dtype, bpt, img_fmt = FORMATS[name]
                src = ctx.texture((w, h), comps, dtype=dtype)
                dst = ctx.texture((w, h), comps, dtype=dtype)
                src_fbo = ctx.framebuffer(color_attachments=[src])
                dst_fbo = ctx.framebuffer(color_attachments=[dst])
                src_fbo.clear(0.25, 0.5, 0.75, 1.0)
                try:
                    compute = ctx.compute_shader(_CS.format(fmt=img_fmt))
                except moderngl.Error:
                    compute = None

                def blit():
                    ctx.copy_framebuffer(dst_fbo, src_fbo)

                def copy_image():
                    image_copy.copy_2d(src.glo, dst.glo, w, h)

                def frag():
                    dst_fbo.use()
                    src.use(0)
                    fragment["src"].value = 0
                    vao.render(moderngl.TRIANGLES, vertices=3)

                def comp():
                    src.use(0)
                    compute["src"].value = 0
                    dst.bind_to_image(0, read=False, write=True)
                    compute.run((w + 7) // 8, (h + 7) // 8, 1)

                paths = {"blit": blit, "glCopyImageSubData": copy_image if image_copy.available else None,
                         "fragment": frag, "compute": comp if compute is not None else None}
                for path, fn in paths.items():
                    if fn is None:
                        continue
                    one = timed(fn, 1)
                    many = timed(fn, batch)
                    gbs = 2 * w * h * bpt / (many / 1e3) / 1e9
                    rows.append(("warm" if warm else "cold", f"{w}x{h}", name, path, one, many, gbs))
                if compute is not None:
                    compute.release()
                for obj in (src_fbo, dst_fbo, src, dst):
                    obj.release()
    table = Table(title=f"ms per whole-texture copy ({renderer}; {method}; median of 5; batch {batch})")
    for col in ("clocks", "size", "format", "path", "1× ms", "batched ms", "GB/s (batched)"):
        table.add_column(col, justify="right" if col.endswith(("ms", ")")) else "left")
    for clocks, size, fmt, path, one, many, gbs in rows:
        table.add_row(clocks, size, fmt, path, f"{one:.3f}", f"{many:.3f}", f"{gbs:.0f}")
    Console(width=140).print(table)
    best = {}
    for clocks, size, fmt, path, _one, many, _gbs in rows:
        if clocks == "warm":
            key = (size, fmt)
            if key not in best or many < best[key][1]:
                best[key] = (path, many)
    for (size, fmt), (path, many) in sorted(best.items()):
        print(f"fastest {size} {fmt}: {path} {many:.3f} ms")


if __name__ == "__main__":
    main()
