"""Running the gate: a pack and the check's settings turn into one verdict per (profile, scene) and a
report folder.

The gate runs, in order: read ``enigma-check.yaml`` (:mod:`.config`; command-line options override
it) → lint every profile of the set through the GL driver → build every profile → render every scene
at the check size with a NaN/Inf tracer attached (:mod:`enigma_pack.app.render`) → compare with
``GOLDENS/<profile>/<scene>.png`` (:mod:`.verdict`) → write ``results.json``, ``index.html`` and the
case images into a staging folder that replaces the report folder only once it is complete
(:mod:`.report`).

Problems in the pack, its configuration, its scenes or its goldens are diagnostics and verdicts;
anything else (a bug) is raised, and the old report folder is left as it was.
"""

from __future__ import annotations

import dataclasses
import json
import re
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from enigma_runtime.capture import write_png
from enigma_runtime.scene import SceneError, load_scene, parse_scene
from PIL import Image

from ... import __version__
from ...build import build_pack
from ...core.atomic import replace_dir, write_atomic
from ...core.diagnostics import Diagnostics, Severity, Span
from ...lint.run import LintOptions, lint_pack
from ...core.manifest import load
from ...pack import PackPathError, PackSource
from ...resolve.selection import Selection
from ..flip import flip_heat_map
from ..imagediff import METRIC, compare, heat_map
from ..glworker import GLWorker
from ..render import DebugOptions, open_context, render_frame, scene_selection
from .config import (
    CONFIG_NAME,
    DEFAULT_PROFILE,
    DEFAULT_SIZE,
    DEFAULT_TIMEOUT_S,
    CheckOptions,
    SceneRef,
    cli_scenes,
    load_config,
    pack_root,
    pack_source,
    unique_scenes,
)
from .report import staging_dir, write_report
from .verdict import CaseResult, CheckResult, Evidence, Status, Verdict, judge, written

__all__ = ["Progress", "run_check", "shard_cases"]

Progress = Callable[[str, int, int, str], None]

_UNSAFE = re.compile(r"[^A-Za-z0-9_.+-]+")
#: What reading a golden PNG can raise for a file that is not one (Pillow's own errors are OSErrors).
_IMAGE_ERRORS = (OSError, ValueError, SyntaxError, Image.DecompressionBombError)


@dataclass
class _Run:
    """State shared by the steps of one :func:`run_check`."""

    pack: Path
    options: CheckOptions
    result: CheckResult
    diags: Diagnostics
    staging: Path | None
    progress: Progress | None
    ctx: object | None = None  # a GL context, or the GLWorker that renders under the time limit
    timeout: float = 0.0
    nonfinite: str = "fail"
    lint_spans: set = field(default_factory=set)


def _safe(name: str) -> str:
    return _UNSAFE.sub("_", name).strip("._") or "_"


def _first_line(text: str) -> str:
    return next((ln.strip() for ln in str(text).splitlines() if ln.strip()), "")


def _read_png(path: Path) -> np.ndarray:
    with Image.open(path) as img:
        return np.asarray(img.convert("RGB"))


def _write_text_atomic(path: Path, text: str) -> None:
    write_atomic(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def _load_scenes(run: _Run, refs: tuple[SceneRef, ...], source: PackSource | None) -> dict:
    """Scene key -> Scene, or -> (code, message) when it cannot be loaded (reported once here)."""
    def problem(exc) -> tuple[str, Span | None]:
        message = str(exc)
        where = exc.path or "<scene>"
        if exc.line is not None:
            where += f":{exc.line}" + (f":{exc.column}" if exc.column is not None else "")
        if message.startswith(where + ": "):
            message = message[len(where) + 2:]
        span = Span(exc.path, exc.line or 1, exc.column or 1) if exc.path else None
        return message, span

    out: dict = {}
    for ref in refs:
        try:
            if ref.pack_path is not None:
                if source is None or not source.is_file(ref.pack_path):
                    raise FileNotFoundError(ref.pack_path)
                text = source.read_text(ref.pack_path)
                out[ref.key] = parse_scene(text, path=ref.pack_path, default_name=ref.key)
            elif ref.file is not None:
                if not ref.file.is_file():
                    raise FileNotFoundError(str(ref.file))
                out[ref.key] = load_scene(ref.file)
            else:
                out[ref.key] = load_scene(ref.spec)
        except FileNotFoundError:
            where = "in the pack" if ref.pack_path is not None else "on disk"
            msg = f"Scene file `{ref.spec}` not found {where}"
            run.diags.emit("EP504", ref.span, msg,
                           help="Name a scene YAML file relative to the pack folder" if ref.pack_path else None)
            out[ref.key] = ("EP504", msg)
        except PackPathError as exc:
            msg = f"Scene file `{ref.spec}` cannot be read: {exc}"
            run.diags.emit("EP503" if exc.reason == "symlink" else "EP504", ref.span, msg)
            out[ref.key] = ("EP504", msg)
        except SceneError as exc:
            message, span = problem(exc)
            if ref.pack_path is None and ref.file is None:
                # An unknown built-in name: the configuration line (or the option) is the place.
                msg = f"Scene `{ref.spec}`: {message}"
                run.diags.emit("EP504", ref.span, msg)
                out[ref.key] = ("EP504", msg)
            else:
                msg = f"Scene `{ref.spec}` cannot be loaded: {message}"
                run.diags.emit("EP439", span or ref.span, msg)
                out[ref.key] = ("EP439", msg)
    return out


def _lint(run: _Run, profiles: tuple[str | None, ...]) -> None:
    counts = {"ran": True, "profiles": [p or DEFAULT_PROFILE for p in profiles], "errors": 0, "warnings": 0}
    seen: set = set()
    for prof in profiles:
        def progress(what: str, i: int, n: int, _label=prof or DEFAULT_PROFILE) -> None:
            if run.progress:
                run.progress("lint", i, n, f"lint {_label}: {what}")

        lint_result = lint_pack(run.pack, LintOptions(selection=Selection(profile=prof)), progress)
        for d in lint_result.diagnostics:
            key = (d.code, d.span, d.message)
            if key in seen:
                continue
            seen.add(key)
            if d.severity is Severity.ERROR:
                counts["errors"] += 1
                if d.span is not None:
                    run.lint_spans.add((d.span.path, d.span.line))
            elif d.severity is Severity.WARNING:
                counts["warnings"] += 1
        run.diags.extend(lint_result.diagnostics)
    run.result.lint = counts


def _as_warnings(diags: Diagnostics, code: str) -> Diagnostics:
    """``diags`` with every ``code`` diagnostic turned into a warning (with a note saying why)."""
    out = Diagnostics()
    for d in diags:
        if d.code == code:
            d = dataclasses.replace(d, severity=Severity.WARNING,
                                    notes=d.notes + ("a warning: `nonfinite: warn` in enigma-check.yaml (or `--nonfinite warn`)",))
        out.add(d)
    return out


def _add_runtime_diagnostics(run: _Run, diags) -> None:
    """Runtime diagnostics, minus compile errors lint already reported at the same line."""
    for d in diags:
        if (run.result.lint["ran"] and d.code in ("EP431", "EP432") and d.span is not None
                and (d.span.path, d.span.line) in run.lint_spans):
            continue
        run.diags.add(d)


def _open_context(run: _Run) -> None:
    if run.timeout:
        worker = GLWorker()
        if not worker.start():
            run.diags.extend(worker.diagnostics)
            return
        run.ctx, info = worker, worker.info
    else:
        run.ctx = open_context(run.diags)
        if run.ctx is None:
            return
        info = run.ctx.info
    run.result.renderer = str(info.get("GL_RENDERER", "")) or None
    run.result.gl_version = str(info.get("GL_VERSION", "")) or None


def _render(run: _Run, manifest: dict, root: Path, scene, size: tuple[int, int]):
    """Render one frame with a fresh pipeline (so a case never depends on the cases before it).

    Returns:
        ``(rgb image or None, EP444 message or None, (code, error message) or None, compile failure?)``.
    """
    if isinstance(run.ctx, GLWorker):
        frame = run.ctx.render_frame(manifest, root, scene, size, run.timeout, DebugOptions(check_finite=True))
    else:
        frame = render_frame(manifest, root, run.ctx, scene, size, DebugOptions(check_finite=True))
    if run.nonfinite == "warn" and frame.nonfinite is not None:
        # The pack writes non-finite values on purpose: said as a warning, the case judged by its image.
        frame.diagnostics = _as_warnings(frame.diagnostics, "EP444")
        frame.nonfinite = None
    _add_runtime_diagnostics(run, frame.diagnostics)
    if frame.image is None and frame.error is None:
        # Stopped past the time limit (EP448) or the GL process died (EP449); the next case gets
        # a fresh process.
        first = next((d for d in frame.diagnostics if d.code in ("EP448", "EP449")), None)
        if first is None:
            return None, None, ("EP508", "The pipeline did not run"), False
        where = f" at {first.span}" if first.span is not None else ""
        return None, None, (first.code, f"{first.message}{where}"), False
    if frame.error is not None:
        found = frame.error_diagnostics
        first = found[0] if found else None
        where = f" at {first.span}" if first is not None and first.span is not None else ""
        what = first.message if first is not None else str(frame.error)
        return None, None, ("EP508", f"The pipeline did not run{where}: {_first_line(what)}"), frame.program_failed
    nonfinite = None
    if frame.nonfinite is not None:
        nonfinite = next((d.message for d in frame.diagnostics if d.code == "EP444"),
                         f"Pass `{frame.nonfinite.pass_id}` wrote non-finite values into `{frame.nonfinite.target}`")
    return np.ascontiguousarray(frame.image[..., :3]), nonfinite, None, False


def _sidecar(path: Path) -> dict | None:
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return info if isinstance(info, dict) and isinstance(info.get("renderer"), str) else None


def _judge(run: _Run, profile: str | None, ref: SceneRef, image: np.ndarray, nonfinite: str | None) -> CaseResult:
    """Compare one render with its golden (or record it), writing the case's report images."""
    res = run.result
    label, key = _safe(profile or DEFAULT_PROFILE), _safe(ref.key)
    tol = res.tolerance
    png = res.goldens / label / f"{key}.png"
    meta = png.with_suffix(".json")
    rel = f"{label}/{key}"
    paths: dict = {"golden_file": str(png)}

    def stage(name: str, write) -> str | None:
        if run.staging is None:
            return None
        target = run.staging / f"{rel}.{name}.png"
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            write(target)
        except OSError as exc:
            run.diags.emit("EP515", None, f"Cannot write the report image `{rel}.{name}.png`: {exc.strerror or exc}")
            return None
        return f"{rel}.{name}.png"

    paths["render"] = stage("render", lambda p: write_png(image, p))
    golden = None
    unreadable = None
    if png.is_file():
        try:
            golden = _read_png(png)
        except _IMAGE_ERRORS as exc:
            unreadable = f"Golden `{png}` cannot be read: {_first_line(exc) or type(exc).__name__}"
    cmp = None
    if golden is not None:
        paths["golden"] = stage("golden", lambda p: shutil.copyfile(png, p))
        if golden.shape == image.shape:
            cmp = compare(golden, image, tol, flip=True)
            paths["diff"] = stage("diff", lambda p: write_png(heat_map(cmp.diff), p))
            paths["flip_map"] = stage("flip", lambda p: write_png(flip_heat_map(cmp.flip_map), p))
    h, w = image.shape[:2]
    ev = Evidence(png, (w, h), golden, unreadable, cmp, _sidecar(meta) if golden is not None else None,
                  res.renderer, nonfinite)

    if nonfinite is None and run.options.update_goldens:
        sidecar = {"renderer": res.renderer, "gl_version": res.gl_version, "size": [w, h],
                   "profile": profile or DEFAULT_PROFILE, "scene": ref.key, "metric": METRIC,
                   "tolerance": tol.to_json(), "tool": f"enigma-pack {__version__}"}
        try:
            write_png(image, png)
            _write_text_atomic(meta, json.dumps(sidecar, indent=2) + "\n")
        except OSError as exc:
            verdict = Verdict(Status.ERROR, "EP514", f"Cannot write the golden `{png}`: {exc.strerror or exc}")
        else:
            verdict = written(ev, tol)
    else:
        verdict = judge(ev, tol, run.diags)
    metrics = {"mean": cmp.mean, "share": cmp.share, "max": cmp.max, "flip": cmp.flip} if cmp is not None else {}
    return CaseResult(profile or DEFAULT_PROFILE, ref.key, verdict.status, verdict.message, verdict.code, **metrics,
                      **paths, golden_renderer=verdict.golden_renderer)


def _check_profile(run: _Run, profile: str | None, refs: tuple[SceneRef, ...], scenes: dict, done: list[int],
                   total: int) -> None:
    res = run.result
    label = profile or DEFAULT_PROFILE

    def tick(ref: SceneRef) -> None:
        done[0] += 1
        if run.progress:
            run.progress("cases", done[0], total, f"{label}/{ref.key}")

    with tempfile.TemporaryDirectory(prefix="enigma-check-") as tmp:
        out = Path(tmp) / "build"
        build = build_pack(run.pack, out, Selection(profile=profile))
        run.diags.extend(build.diagnostics)
        broken = None
        if not build.ok:
            n = len(build.errors)
            first = build.errors[0]
            broken = ("EP507", (f"The pack does not build with profile `{label}`: {n} error{'s' if n != 1 else ''}, "
                                f"first {first.concise()}"))
        elif run.ctx is None:
            broken = ("EP508", "No OpenGL context to render with")
        manifest = None if broken else load(out)
        extra: dict = {}  # scene options -> that build's (manifest, folder), or why it failed
        for ref in refs:
            scene = scenes[ref.key]
            if broken is None and isinstance(scene, tuple):
                res.cases.append(CaseResult(label, ref.key, Status.ERROR, scene[1], scene[0]))
            elif broken is not None:
                res.cases.append(CaseResult(label, ref.key, Status.ERROR, broken[1], broken[0]))
            else:
                built = _scene_build(run, profile, label, scene, (manifest, out), extra, Path(tmp))
                if isinstance(built, tuple) and isinstance(built[0], str):
                    res.cases.append(CaseResult(label, ref.key, Status.ERROR, built[1], built[0]))
                    tick(ref)
                    continue
                image, nonfinite, error, compile_failed = _render(run, built[0], built[1], scene, res.size)
                if error is not None and scene.options:
                    # The scene's own build failed to compile: the profile's other scenes may not.
                    compile_failed = False
                if error is not None:
                    res.cases.append(CaseResult(label, ref.key, Status.ERROR, error[1], error[0]))
                    if compile_failed:
                        # Every scene of this build compiles the same programs: fail them alike.
                        broken = error
                else:
                    res.cases.append(_judge(run, profile, ref, image, nonfinite))
            tick(ref)


def shard_cases(profiles: tuple, refs: tuple, shard: tuple[int, int] | None) -> list[tuple]:
    """The (profile, scene) cases of shard ``(K, N)``: every N-th case of the profile-major order,
    starting with the K-th — deterministic, and the shards of one grid are disjoint and cover it."""
    cases = [(p, r) for p in profiles for r in refs]
    if shard is None:
        return cases
    k, n = shard
    return [c for i, c in enumerate(cases) if i % n == k - 1]


def _scene_build(run: _Run, profile: str | None, label: str, scene, base: tuple, extra: dict, tmp: Path):
    """The (manifest, folder) a scene renders with: the profile's build, or — for a scene with
    ``options:`` — a build of the profile with them on top (made once per set of options); or
    ``(code, message)`` when that build fails."""
    if not scene.options:
        return base
    if scene.options not in extra:
        out = tmp / f"build-{len(extra) + 1}"
        built = build_pack(run.pack, out, scene_selection(Selection(profile=profile), scene))
        run.diags.extend(built.diagnostics)
        if built.ok:
            extra[scene.options] = (load(out), out)
        else:
            first = built.errors[0]
            extra[scene.options] = ("EP507", (f"The pack does not build with profile `{label}` and the options of "
                                              f"scene `{scene.name}`: first {first.concise()}"))
    return extra[scene.options]


def run_check(pack: Path, options: CheckOptions | None = None, progress: Progress | None = None) -> CheckResult:
    """Run the gate on ``pack`` and write the report; never raises for problems in the pack.

    Args:
        pack: The pack folder (or its ``shaders/`` folder, or a .zip).
        options: Command-line overrides and switches.
        progress: Called as ``progress(step, done, total, what)`` with step ``lint`` or ``cases``.

    Returns:
        The result; :attr:`CheckResult.ok` is the gate's verdict. The report folder is replaced only
        by a complete new report (an exception leaves the old one as it was).
    """
    pack = Path(pack)
    options = options or CheckOptions()
    diags = Diagnostics()
    config = load_config(pack, diags)
    size = options.size or config.size or DEFAULT_SIZE
    goldens = options.goldens or config.goldens or pack_root(pack) / "goldens"
    tolerance = config.tolerance
    if options.flip is not None:
        tolerance = dataclasses.replace(tolerance, flip=options.flip)
    result = CheckResult(pack=pack, size=size, goldens=goldens, tolerance=tolerance,
                         update_goldens=options.update_goldens, config=config.path, shard=options.shard)
    if options.profiles:
        profiles = tuple(None if p == DEFAULT_PROFILE else p for p in options.profiles)
    else:
        profiles = config.profiles or (None,)
    profiles = tuple(dict.fromkeys(profiles))
    if options.scenes:
        refs = cli_scenes(options.scenes)
    elif config.scenes is not None:
        refs = config.scenes
        if not refs and not diags.has_errors:
            diags.emit("EP506", None, f"`scenes` in `{CONFIG_NAME}` is empty; nothing to check",
                       help="List at least one scene, or remove `scenes` to check the `default` scene")
    else:
        refs = (SceneRef("default", "default"),)
    refs = unique_scenes(refs, diags)

    staging = staging_dir(options.report, pack, diags)
    timeout = options.timeout if options.timeout is not None else config.timeout
    run = _Run(pack, options, result, diags, staging, progress,
               timeout=DEFAULT_TIMEOUT_S if timeout is None else timeout,
               nonfinite=options.nonfinite or config.nonfinite or "fail")
    try:
        if not diags.has_errors:
            cases = shard_cases(profiles, refs, options.shard)
            if options.lint and (options.shard is None or options.shard[0] == 1):
                _lint(run, tuple(dict.fromkeys(p for p, _r in cases)) or profiles)
            mine = {(p, r.key) for p, r in cases}
            scenes = _load_scenes(run, tuple(dict.fromkeys(r for _p, r in cases)), pack_source(pack))
            _open_context(run)
            done = [0]
            try:
                for prof in profiles:
                    these = tuple(r for r in refs if (prof, r.key) in mine)
                    if these:
                        _check_profile(run, prof, these, scenes, done, len(cases))
            finally:
                if run.ctx is not None:
                    run.ctx.release()
        result.diagnostics = diags.sorted()
        if staging is not None:
            write_report(result, staging)
            try:
                replace_dir(staging, options.report)
            except OSError as exc:
                diags.emit("EP515", None, f"Cannot replace the report `{options.report}`: {exc.strerror or exc}",
                           help="Pass a writable folder to `--report`")
                result.diagnostics = diags.sorted()
            else:
                result.report = options.report
                staging = None
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
    return result
