"""Showcase benchmark: GPU milliseconds per pass for EnigmaDefault, per quality profile and showcase scene.
Prints tables; asserts nothing.

    python3 benchmarks/bench_showcase.py [--size 160x90] [--profile POTATO --profile ULTRA ...]
                                         [--scene showcase_noon_water ...] [--frames 3] [--warmup 1]
                                         [--method auto|query|sync] [--fullscreen auto|fragment|compute]
                                         [--pack PATH] [--json OUT.json]

``packs/EnigmaDefault`` (or ``--pack``, a copy of it at some other revision) is built once per
quality profile (POTATO, LOW, MEDIUM, HIGH, ULTRA by default) into a temporary manifest, with the
compiler in this process. Every showcase scene
(``runtime/scenes/showcase_*.yaml``) is then rendered with a fresh pipeline per profile and scene,
so no temporal state carries from one scene into the next: ``--warmup`` frames first (they also
build the scene's meshes and the atlas), then ``--frames`` measured frames. Per-pass times are
taken the way ``bench_render.py`` takes them: GL timer queries on a GPU, ``glFinish`` after every
pass plus wall time on a CPU rasteriser such as llvmpipe, where deferred binning makes timer
queries meaningless (``--method auto`` picks by the GL renderer string). ``--fullscreen`` is passed
to the runtime as is; its default, ``auto``, runs eligible fullscreen passes as compute dispatches
on NVIDIA and as fragment draws elsewhere, which is what ``enigma-pack render`` does.

One table per profile has a row per pass and a column per scene (median ms over the measured
frames), then the frame total (median over frames of the sum of the passes) and the wall time of
``Pipeline.render`` (which also reads the final image back). A summary table gives the frame total
per profile and scene, and a last table the costliest passes of each profile (mean over scenes).
Runtime warnings (EP433-EP447) and any build or render failure are listed at the end; a build or
compile failure skips that profile, a render failure that scene, and the run goes on. ``--json``
also writes every raw sample, with the Unix times each run started and ended (to line it up with
clock or power logs taken beside it).

It needs only numpy, Pillow, moderngl, glcontext, pyyaml, click, rich, lark and networkx, and runs
from a plain checkout (the helpers come from ``bench_render.py`` beside it, which finds
``enigma_pack`` and ``runtime/`` as ``enigma_runtime`` when they are not installed), so the same
command runs on a GPU machine.
"""

from __future__ import annotations

import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from bench_render import (  # noqa: E402
    _import_paths,
    pass_key,
    pick_method,
    sample_frames,
    supports_fullscreen_option,
    supports_render_timings,
    timed_pipeline_class,
)

_import_paths()

import click  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn  # noqa: E402
from rich.table import Table  # noqa: E402

PACK = REPO / "packs" / "EnigmaDefault"
PROFILES = ("POTATO", "LOW", "MEDIUM", "HIGH", "ULTRA")
SCENE_PREFIX = "showcase_"
TOP_PASSES = 5


def showcase_scenes() -> list[str]:
    """Names of the runtime's built-in showcase scenes, sorted."""
    from enigma_runtime.scene import builtin_scenes

    return [name for name in builtin_scenes() if name.startswith(SCENE_PREFIX)]


def short(scene: str) -> str:
    """A scene's column label: its name without the ``showcase_`` prefix."""
    return scene[len(SCENE_PREFIX):] if scene.startswith(SCENE_PREFIX) else scene


def build_profile(pack: Path, profile: str, out: Path) -> tuple[dict | None, list[str], str | None]:
    """Build EnigmaDefault with one profile: ``(manifest, warnings, error)``; no manifest on failure."""
    from enigma_pack.build import build_pack
    from enigma_pack.core.manifest import load
    from enigma_pack.resolve.resolver import Selection

    result = build_pack(pack, out, Selection(profile=profile))
    warnings = [d.concise() for d in result.diagnostics if d not in result.errors]
    if not result.ok:
        return None, warnings, "; ".join(d.concise() for d in result.errors[:5])
    return load(out), warnings, None


def measure(ctx, manifest: dict, root: Path, scene, size, frames: int, warmup: int, method: str,
            fullscreen: str) -> dict:
    """Render ``warmup + frames`` frames of ``scene`` with a fresh pipeline and return the raw samples.

    Returns:
        ``{"passes": {pass key: [ms per measured frame]}, "frame_ms": [...], "wall_ms": [...],
        "lowering": [...], "warnings": [...], "started_at": t0, "ended_at": t1}``.
    """
    from enigma_pack.core.diagnostics import Diagnostics
    from enigma_runtime.pipeline import Pipeline

    own_queries = method == "query" and supports_render_timings()
    cls = Pipeline if own_queries else timed_pipeline_class(method)
    kwargs = {"fullscreen": fullscreen} if supports_fullscreen_option() else {}
    diags = Diagnostics()
    started_at = time.time()
    pipe = cls.from_manifest(manifest, root, ctx, size, diags, **kwargs)
    try:
        per_pass, frame_ms, wall_ms = sample_frames(pipe, scene, frames, warmup, own_queries)
        lowering = [{"pass": e.pass_id, "mode": e.mode, "reason": e.reason}
                    for e in getattr(pipe, "lowering_report", lambda: [])()]
        return {"passes": per_pass, "frame_ms": frame_ms, "wall_ms": wall_ms, "lowering": lowering,
                "warnings": [d.concise() for d in diags.sorted()],
                # Unix times, to line the run up with clock or power logs taken beside it.
                "started_at": started_at, "ended_at": time.time()}
    finally:
        pipe.release()


def _ms(value: float | None, digits: int = 3) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def _median(samples: list[float] | None) -> float | None:
    return statistics.median(samples) if samples else None


def profile_table(profile: str, manifest: dict, results: dict[str, dict], scenes: list[str], title: str) -> Table:
    """Rows = passes (manifest order), columns = scenes, cells = median ms; then frame total and wall."""
    passes = manifest.get("passes") or []
    table = Table(title=title, title_justify="left")
    table.add_column("#", justify="right")
    table.add_column("pass", no_wrap=True)
    table.add_column("kind", no_wrap=True)
    for scene in scenes:
        table.add_column(short(scene), justify="right")
    for index in range(len(passes)):
        key = pass_key(passes, index)
        cells = [_median(results[s]["passes"].get(key)) if s in results else None for s in scenes]
        if all(ms is None for ms in cells):
            continue  # a pass with no runner, or one that drew nothing in any scene
        table.add_row(str(index), key, str(passes[index].get("kind")), *(_ms(ms) for ms in cells))
    table.add_section()
    table.add_row("", "frame (sum of passes)", "",
                  *(_ms(_median(results[s]["frame_ms"]), 2) if s in results else "—" for s in scenes))
    table.add_row("", "render() wall, with read-back", "",
                  *(_ms(_median(results[s]["wall_ms"]), 2) if s in results else "—" for s in scenes))
    return table


def costliest(results: dict[str, dict], scenes: list[str], count: int = TOP_PASSES) -> list[tuple[str, float]]:
    """The ``count`` passes with the highest mean (over scenes) of their median ms."""
    means: dict[str, list[float]] = {}
    for scene in scenes:
        for key, samples in (results.get(scene) or {}).get("passes", {}).items():
            means.setdefault(key, []).append(statistics.median(samples))
    ranked = sorted(((k, statistics.fmean(v)) for k, v in means.items()), key=lambda kv: -kv[1])
    return ranked[:count]


@click.command()
@click.option("--size", "size_text", default="160x90", show_default=True, metavar="WxH", help="Frame size.")
@click.option("--profile", "profiles", multiple=True, type=click.Choice(PROFILES, case_sensitive=False),
              help="Quality profile (repeatable; default all five).")
@click.option("--scene", "scene_names", multiple=True, metavar="NAME|FILE",
              help="Scene name or YAML file (repeatable; default every showcase scene).")
@click.option("--frames", type=click.IntRange(min=1), default=3, show_default=True, help="Measured frames per run.")
@click.option("--warmup", type=click.IntRange(min=0), default=1, show_default=True, help="Frames rendered before measuring.")
@click.option("--method", type=click.Choice(["auto", "query", "sync"]), default="auto", show_default=True,
              help="query: GL timer queries; sync: glFinish after every pass and wall time; auto: sync on a CPU "
                   "rasteriser (llvmpipe), query on a GPU.")
@click.option("--fullscreen", type=click.Choice(["auto", "fragment", "compute"]), default="auto", show_default=True,
              help="How fullscreen passes run (the runtime's option; auto = compute on NVIDIA only).")
@click.option("--pack", type=click.Path(exists=True, file_okay=False, path_type=Path), default=PACK,
              help="The EnigmaDefault pack folder (default: the checkout's packs/EnigmaDefault).")
@click.option("--json", "json_out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the raw samples as JSON.")
def main(size_text, profiles, scene_names, frames, warmup, method, fullscreen, pack, json_out) -> None:
    """Print per-pass GPU ms for EnigmaDefault's profiles over the showcase scenes."""
    from enigma_pack.app.options import parse_size
    from enigma_runtime.context import ContextError, create_context
    from enigma_runtime.pipeline import PipelineError, ProgramError
    from enigma_runtime.scene import SceneError, load_scene

    console = Console() if sys.stdout.isatty() else Console(width=220)
    try:
        size = parse_size(size_text)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--size") from None
    profile_list = [p.upper() for p in profiles] or list(PROFILES)
    names = list(scene_names) or showcase_scenes()
    if not names:
        raise click.ClickException("no showcase scenes found (runtime/scenes/showcase_*.yaml)")
    scenes = {}
    try:
        for name in names:
            scenes[name] = load_scene(name)
    except SceneError as exc:
        raise click.ClickException(str(exc)) from None
    try:
        ctx = create_context()
    except ContextError as exc:
        raise click.ClickException(str(exc)) from None
    info = ctx.info
    renderer = info.get("GL_RENDERER", "?")
    method = pick_method(method, renderer)
    how = "GL timer queries" if method == "query" else "glFinish after each pass, wall time"
    console.print(f"GL renderer: [bold]{renderer}[/] ({info.get('GL_VERSION', '?')}, {info.get('GL_VENDOR', '?')}); "
                  f"{size[0]}x{size[1]}; median of {frames} frames after {warmup} warm-up; per-pass times by {how}; "
                  f"fullscreen={fullscreen}; pack {pack}")

    raw: dict = {
        "gl": {"renderer": renderer, "version": info.get("GL_VERSION", "?"), "vendor": info.get("GL_VENDOR", "?")},
        "size": list(size), "frames": frames, "warmup": warmup, "method": method, "fullscreen": fullscreen,
        "pack": str(pack), "scenes": names, "profiles": {},
    }
    manifests: dict[str, dict] = {}
    results: dict[str, dict[str, dict]] = {}
    failures: list[str] = []
    warnings: dict[str, list[str]] = {}  # warning text -> where it appeared
    tmp = Path(tempfile.mkdtemp(prefix="enigma-bench-showcase-"))
    progress = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                        console=console, disable=not console.is_terminal)
    started = time.perf_counter()
    with progress:
        task = progress.add_task("building", total=len(profile_list) * len(names))
        for profile in profile_list:
            progress.update(task, description=f"{profile}: building")
            root = tmp / profile
            manifest, build_warnings, error = build_profile(pack, profile, root)
            entry = raw["profiles"][profile] = {"build_warnings": build_warnings, "error": error, "scenes": {}}
            for text in build_warnings:
                warnings.setdefault(text, []).append(f"{profile} (build)")
            if manifest is None:
                failures.append(f"{profile}: build failed: {error}")
                progress.advance(task, len(names))
                continue
            manifests[profile] = manifest
            entry["passes"] = [{"key": pass_key(manifest["passes"], i), "kind": p.get("kind")}
                               for i, p in enumerate(manifest.get("passes") or [])]
            results[profile] = {}
            for done, name in enumerate(names):
                progress.update(task, description=f"{profile}: {short(name)}")
                try:
                    res = measure(ctx, manifest, root, scenes[name], size, frames, warmup, method, fullscreen)
                except ProgramError as exc:
                    # A program that does not compile fails every scene alike: skip the profile.
                    failures.append(f"{profile}: {str(exc).splitlines()[0]}")
                    entry["error"] = str(exc)
                    progress.advance(task, len(names) - done)
                    break
                except PipelineError as exc:
                    failures.append(f"{profile} / {name}: {type(exc).__name__}: {str(exc).splitlines()[0]}")
                    entry["scenes"][name] = {"error": str(exc)}
                else:
                    results[profile][name] = res
                    entry["scenes"][name] = res
                    for text in res["warnings"]:
                        warnings.setdefault(text, []).append(f"{profile}/{short(name)}")
                progress.advance(task)
    raw["seconds"] = time.perf_counter() - started

    for profile in profile_list:
        if not results.get(profile):
            continue
        console.print(profile_table(profile, manifests[profile], results[profile], names,
                                    f"{pack.name} {profile}: ms per pass, {size[0]}x{size[1]} — {renderer}"))
        lowered = sorted({e["pass"] for r in results[profile].values() for e in r["lowering"] if e["mode"] == "compute"})
        if lowered:
            console.print(f"  fullscreen passes run as compute dispatches: {', '.join(lowered)}")

    summary = Table(title=f"{pack.name} frame ms (sum of passes, median) by profile and scene, "
                          f"{size[0]}x{size[1]} — {renderer}", title_justify="left")
    summary.add_column("profile", no_wrap=True)
    for name in names:
        summary.add_column(short(name), justify="right")
    summary.add_column("mean", justify="right")
    for profile in profile_list:
        if not results.get(profile):
            summary.add_row(profile, *("—" for _ in names), "—")
            continue
        cells = [_median(results[profile][n]["frame_ms"]) if n in results[profile] else None for n in names]
        done = [c for c in cells if c is not None]
        summary.add_row(profile, *(_ms(c, 2) for c in cells), _ms(statistics.fmean(done) if done else None, 2))
    console.print(summary)

    top = Table(title=f"Costliest passes per profile (mean over scenes of the median ms) — {renderer}",
                title_justify="left")
    top.add_column("profile", no_wrap=True)
    for rank in range(1, TOP_PASSES + 1):
        top.add_column(f"#{rank}", no_wrap=True)
    for profile in profile_list:
        if results.get(profile):
            ranked = costliest(results[profile], names)
            top.add_row(profile, *(f"{k} {ms:.3f}" for k, ms in ranked), *("" for _ in range(TOP_PASSES - len(ranked))))
    console.print(top)

    if warnings:
        console.print("[yellow]warnings[/]:")
        for text, where in warnings.items():
            shown = ", ".join(where[:6]) + (f", … ({len(where)} runs)" if len(where) > 6 else "")
            console.print(f"  {text}  [dim][{shown}][/]", highlight=False)
    for line in failures:
        console.print(f"[red]failed[/]: {line}", highlight=False)
    console.print(f"{raw['seconds']:.1f} s for {sum(len(r) for r in results.values())} profile x scene runs")
    if json_out is not None:
        json_out.write_text(json.dumps(raw, indent=1), encoding="utf-8")
        console.print(f"raw samples written to {json_out}")
    ctx.release()


if __name__ == "__main__":
    main()
