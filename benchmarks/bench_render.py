"""Render benchmark: milliseconds per pass and per frame for built packs, read against the copy
bandwidth of the same GL device. Prints tables; asserts nothing.

    python3 benchmarks/bench_render.py [--size 320x180 --size 1280x720] [--fullscreen fragment|compute|both]
                                       [--pack PATH|NAME ...] [--scene default] [--frames 8] [--warmup 2]
                                       [--method auto|query|sync]

Each pack is built into a temporary manifest first (the compiler runs in this process), then the
default scene is rendered at every size (and, with ``--fullscreen both``, with fullscreen passes as
fragment draws and as compute dispatches, the runtime's ``fullscreen=`` option). Per-pass times come
from GL timer queries on a GPU (``Pipeline.render(timings=True)``), and from ``glFinish`` plus wall
time on a CPU rasteriser, where deferred binning makes timer queries meaningless (``--method``). The
table gives each pass's median over the measured frames, their sum, and the wall time of
``Pipeline.render`` (which also reads the final image back). The copy rows time a framebuffer blit
and a fullscreen ``texelFetch`` copy of an RGBA16F texture of the frame's size; their GB/s count the
bytes read plus the bytes written, so a fullscreen pass near the shader-copy time is bandwidth bound.

It needs only numpy, Pillow, moderngl, glcontext, pyyaml, click, rich, lark and networkx, and runs
from a plain checkout (``enigma_pack`` and the ``runtime/`` folder as ``enigma_runtime`` are found
beside this script when they are not installed), so the same command runs on a GPU machine.
"""

from __future__ import annotations

import importlib.util
import inspect
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent


def _import_paths() -> None:
    """Make ``enigma_pack`` and ``enigma_runtime`` importable from a checkout that is not installed."""
    if str(REPO) not in sys.path:
        sys.path.insert(0, str(REPO))
    try:
        import enigma_runtime  # noqa: F401
    except ImportError:
        spec = importlib.util.spec_from_file_location(
            "enigma_runtime", REPO / "runtime" / "__init__.py", submodule_search_locations=[str(REPO / "runtime")]
        )
        module = importlib.util.module_from_spec(spec)
        sys.modules["enigma_runtime"] = module
        spec.loader.exec_module(module)


_import_paths()

import click  # noqa: E402
import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

DEFAULT_SIZES = ("320x180", "1280x720")
DEFAULT_PACKS = ("engine", str(REPO / "tests" / "packs" / "flips"))

_COPY_VS = """#version 330 core
void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    gl_Position = vec4(p, 0.0, 1.0);
}
"""
_COPY_FS = """#version 330 core
uniform sampler2D source;
layout(location = 0) out vec4 color;
void main() {
    color = texelFetch(source, ivec2(gl_FragCoord.xy), 0);
}
"""


def pass_key(passes: list[dict], index: int) -> str:
    """A pass's id, with ``#index`` when the id occurs twice (the runtime's ``last_timings`` keys)."""
    pid = str(passes[index].get("id", f"pass{index}"))
    return f"{pid}#{index}" if sum(1 for p in passes if str(p.get("id")) == pid) > 1 else pid


def timed_pipeline_class(method: str):
    """A :class:`Pipeline` whose pass runners are timed one by one, for runtimes or drivers that need it.

    ``query`` wraps each runner in a GL timer query (runtimes without ``render(timings=True)``);
    ``sync`` runs each pass to completion (``glFinish``) and takes the wall time: on a CPU
    rasteriser such as llvmpipe the GL work is deferred and binned, so a timer query around the
    commands does not bracket the work they cause, while the wall time of a finished pass is
    exactly the device's time. The runners are looked up in the class's ``_RUNNERS`` table on every
    pass, so a subclass times precisely the passes and nothing of the frame set-up around them.
    """
    from enigma_runtime.pipeline import Pipeline

    def wrap(runner):
        def run(self, index, spec, frame, gpu):
            if method == "sync":
                self.ctx.finish()
                start = time.perf_counter()
                runner(self, index, spec, frame, gpu)
                self.ctx.finish()
                self.bench_sync[index] = (time.perf_counter() - start) * 1e3
                return
            query = self.bench_queries.get(index)
            if query is None:
                query = self.bench_queries[index] = self.ctx.query(time=True)
            with query:
                runner(self, index, spec, frame, gpu)
            self.bench_sync[index] = None

        return run

    class TimedPipeline(Pipeline):
        _RUNNERS = {kind: wrap(runner) for kind, runner in Pipeline._RUNNERS.items()}

        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.bench_queries: dict[int, object] = {}
            self.bench_sync: dict[int, float | None] = {}

        def pass_times(self) -> dict[str, float]:
            """Milliseconds per pass key of the last frame (reading a query waits for its result)."""
            out = {}
            for index, ms in self.bench_sync.items():
                out[pass_key(self.passes, index)] = ms if ms is not None else self.bench_queries[index].elapsed / 1e6
            self.bench_sync = {}
            return out

        def release(self) -> None:
            # moderngl 5.13's Query has no release(); older and newer ones may.
            for query in self.bench_queries.values():
                getattr(query, "release", lambda: None)()
            self.bench_queries.clear()
            super().release()

    return TimedPipeline


def supports_render_timings() -> bool:
    from enigma_runtime.pipeline import Pipeline

    return "timings" in inspect.signature(Pipeline.render).parameters


def supports_fullscreen_option() -> bool:
    from enigma_runtime.pipeline import Pipeline

    return "fullscreen" in inspect.signature(Pipeline.from_manifest).parameters


def resolve_pack(spec: str) -> Path:
    from enigma_pack._paths import pack_path

    path = Path(spec)
    if path.is_dir():
        return path
    named = pack_path(spec)
    if named.is_dir():
        return named
    raise click.BadParameter(f"`{spec}` is neither a pack folder nor a bundled pack name", param_hint="--pack")


def build(pack: Path, out: Path) -> dict:
    from enigma_pack.build import build_pack
    from enigma_pack.core.manifest import load

    result = build_pack(pack, out)
    if not result.ok:
        raise click.ClickException(f"{pack} does not build: " + "; ".join(d.concise() for d in result.errors[:5]))
    return load(out)


def sample_frames(pipe, scene, frames: int, warmup: int, own_queries: bool):
    """Render ``warmup + frames`` frames; return ``(ms per pass key per measured frame, frame sums,
    render() wall times)``. ``own_queries``: the runtime times passes itself (``timings=True``),
    else ``pipe`` is a :func:`timed_pipeline_class` pipeline."""
    per_pass: dict[str, list[float]] = {}
    frame_ms, wall_ms = [], []
    for i in range(warmup + frames):
        start = time.perf_counter()
        if own_queries:
            pipe.render(scene, timings=True)
        else:
            pipe.render(scene)
        elapsed = (time.perf_counter() - start) * 1e3
        times = dict(pipe.last_timings or {}) if own_queries else pipe.pass_times()
        if i < warmup:
            continue
        for key, ms in times.items():
            per_pass.setdefault(key, []).append(ms)
        frame_ms.append(sum(times.values()))
        wall_ms.append(elapsed)
    return per_pass, frame_ms, wall_ms


def measure_pack(ctx, manifest: dict, root: Path, scene, size, mode: str | None, frames: int, warmup: int,
                 method: str):
    """Per-pass median ms keyed by pass key, frame totals, and the lowering report of one run.

    ``method`` is ``query`` (GL timer queries: the runtime's ``render(timings=True)`` when it has
    one) or ``sync`` (see :func:`timed_pipeline_class`).
    """
    from enigma_runtime.pipeline import Pipeline

    own_queries = method == "query" and supports_render_timings()
    cls = Pipeline if own_queries else timed_pipeline_class(method)
    kwargs = {"fullscreen": mode} if mode is not None else {}
    pipe = cls.from_manifest(manifest, root, ctx, size, **kwargs)
    try:
        per_pass, gpu_sum, wall = sample_frames(pipe, scene, frames, warmup, own_queries)
        rows = {key: statistics.median(v) for key, v in per_pass.items()}
        totals = {"gpu": statistics.median(gpu_sum), "wall": statistics.median(wall)}
        report = getattr(pipe, "lowering_report", lambda: [])()
        return rows, totals, report
    finally:
        pipe.release()


def measure_copies(ctx, size, method: str, repeat: int = 20) -> dict[str, tuple[float, float]]:
    """``{name: (ms per copy, GB/s)}`` for a blit and a shader copy of an RGBA16F texture."""
    import moderngl

    w, h = size
    nbytes = w * h * 8  # RGBA16F
    data = np.random.default_rng(0).random((h, w, 4)).astype(np.float16).tobytes()
    src = ctx.texture(size, 4, data, dtype="f2")
    dst = ctx.texture(size, 4, dtype="f2")
    src_fbo = ctx.framebuffer(color_attachments=[src])
    dst_fbo = ctx.framebuffer(color_attachments=[dst])
    prog = ctx.program(vertex_shader=_COPY_VS, fragment_shader=_COPY_FS)
    vao = ctx.vertex_array(prog, [])
    query = ctx.query(time=True)
    out = {}
    try:
        def blit():
            ctx.copy_framebuffer(dst_fbo, src_fbo)

        def shader_copy():
            dst_fbo.use()
            dst_fbo.viewport = (0, 0, w, h)
            ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            src.use(location=0)
            prog["source"].value = 0
            vao.render(moderngl.TRIANGLES, vertices=3)

        for name, fn in (("blit (glBlitFramebuffer)", blit), ("shader copy (fullscreen texelFetch)", shader_copy)):
            fn()
            ctx.finish()
            samples = []
            for _ in range(3):
                if method == "sync":
                    start = time.perf_counter()
                    for _ in range(repeat):
                        fn()
                    ctx.finish()
                    samples.append((time.perf_counter() - start) * 1e3 / repeat)
                else:
                    with query:
                        for _ in range(repeat):
                            fn()
                    samples.append(query.elapsed / 1e6 / repeat)
            ms = statistics.median(samples)
            out[name] = (ms, 2 * nbytes / (ms * 1e-3) / 1e9 if ms > 0 else float("inf"))
    finally:
        for obj in (query, vao, prog, src_fbo, dst_fbo, src, dst):
            getattr(obj, "release", lambda: None)()
    return out


_SOFTWARE = ("llvmpipe", "softpipe", "swrast", "lavapipe", "swiftshader")


def pick_method(method: str, renderer: str) -> str:
    """``sync`` on a CPU rasteriser, ``query`` on a GPU, unless ``method`` names one."""
    if method != "auto":
        return method
    return "sync" if any(word in renderer.lower() for word in _SOFTWARE) else "query"


def _size_label(size) -> str:
    return f"{size[0]}x{size[1]}"


@click.command()
@click.option("--size", "sizes", multiple=True, metavar="WxH", help=f"Frame size (repeatable; default {', '.join(DEFAULT_SIZES)}).")
@click.option("--fullscreen", "fullscreen", type=click.Choice(["fragment", "compute", "both"]), default="fragment",
              show_default=True, help="How fullscreen passes run, where the runtime offers the choice.")
@click.option("--pack", "packs", multiple=True, metavar="PATH|NAME",
              help="Pack folder or bundled pack name (repeatable; default: the engine pack and tests/packs/flips).")
@click.option("--scene", "scene_spec", default="default", show_default=True, help="Built-in scene name or scene YAML file.")
@click.option("--frames", type=click.IntRange(min=1), default=8, show_default=True, help="Measured frames per run.")
@click.option("--warmup", type=click.IntRange(min=0), default=2, show_default=True, help="Frames rendered before measuring.")
@click.option("--method", type=click.Choice(["auto", "query", "sync"]), default="auto", show_default=True,
              help="query: GL timer queries; sync: glFinish after every pass and wall time; auto: sync on a CPU "
                   "rasteriser (llvmpipe), query on a GPU.")
def main(sizes, fullscreen, packs, scene_spec, frames, warmup, method) -> None:
    """Print per-pass GPU times and copy bandwidth for each pack, size and fullscreen mode."""
    from enigma_pack.app.options import parse_size
    from enigma_runtime.context import ContextError, create_context
    from enigma_runtime.scene import SceneError, load_scene

    console = Console() if sys.stdout.isatty() else Console(width=160)
    try:
        size_list = [parse_size(s) for s in (sizes or DEFAULT_SIZES)]
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--size") from None
    try:
        scene = load_scene(scene_spec)
    except SceneError as exc:
        raise click.ClickException(str(exc)) from None
    try:
        ctx = create_context()
    except ContextError as exc:
        raise click.ClickException(str(exc)) from None
    renderer = ctx.info.get("GL_RENDERER", "?")
    version = ctx.info.get("GL_VERSION", "?")
    method = pick_method(method, renderer)
    how = ("GL timer queries" if method == "query" else "glFinish after each pass, wall time")
    console.print(f"GL renderer: [bold]{renderer}[/] ({version}); scene `{scene.name}`; "
                  f"median of {frames} frames after {warmup} warm-up; per-pass times by {how}")

    wanted = ["fragment", "compute"] if fullscreen == "both" else [fullscreen]
    if supports_fullscreen_option():
        modes: list[str | None] = list(wanted)
    else:
        modes = [None]
        if "compute" in wanted:
            console.print("[yellow]note[/]: this runtime's `Pipeline.from_manifest` has no `fullscreen=` option; "
                          "fullscreen passes run as fragment passes only")

    tmp = Path(tempfile.mkdtemp(prefix="enigma-bench-render-"))
    for spec in packs or DEFAULT_PACKS:
        pack = resolve_pack(spec)
        root = tmp / pack.name
        manifest = build(pack, root)
        passes = manifest.get("passes") or []
        columns = [(size, mode) for size in size_list for mode in modes]
        results = {c: measure_pack(ctx, manifest, root, scene, c[0], c[1], frames, warmup, method) for c in columns}
        table = Table(title=f"{pack.name}: ms per pass — {renderer}", title_justify="left")
        table.add_column("#", justify="right")
        table.add_column("pass", no_wrap=True)
        table.add_column("kind", no_wrap=True)
        for size, mode in columns:
            table.add_column(_size_label(size) + (f" {mode}" if mode else ""), justify="right")
        for index in range(len(passes)):
            key = pass_key(passes, index)
            cells = [results[c][0].get(key) for c in columns]
            if all(ms is None for ms in cells):
                continue  # a pass that draws nothing in this scene (no mesh, no program)
            table.add_row(str(index), key, str(passes[index].get("kind")),
                          *("—" if ms is None else f"{ms:.3f}" for ms in cells))
        table.add_section()
        table.add_row("", "sum of passes", "", *(f"{results[c][1]['gpu']:.2f}" for c in columns))
        table.add_row("", "render() wall, with read-back", "", *(f"{results[c][1]['wall']:.2f}" for c in columns))
        console.print(table)
        for column in columns:
            report = results[column][2]
            if column[1] == "compute" and report:
                lowered = [e.pass_id for e in report if e.mode == "compute"]
                kept = [f"{e.pass_id} ({e.reason})" for e in report if e.mode != "compute"]
                console.print(f"  {_size_label(column[0])} compute: {len(lowered)} of {len(report)} fullscreen passes "
                              f"ran as compute dispatches" + (f"; fragment: {', '.join(kept)}" if kept else ""))

    copies = Table(title=f"Copy bandwidth, RGBA16F, bytes read + written — {renderer}", title_justify="left")
    copies.add_column("size")
    copies.add_column("copy", no_wrap=True)
    copies.add_column("ms", justify="right")
    copies.add_column("GB/s", justify="right")
    for size in size_list:
        for name, (ms, gbs) in measure_copies(ctx, size, method).items():
            copies.add_row(_size_label(size), name, f"{ms:.3f}", f"{gbs:.1f}")
    console.print(copies)
    ctx.release()


if __name__ == "__main__":
    main()
