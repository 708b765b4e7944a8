"""`enigma-pack watch`: edits to a pack turn into rebuilds of only what they invalidate (through the
include DAG), and into preview renders.

A :class:`Watcher` polls the pack's files (stat signatures, no extra dependency), and on a change
rebuilds with a :class:`~enigma_pack.resolve.cache.BuildCache`: flattened stages whose include closure
did not change are reused, so touching one shared header re-flattens exactly its dependants.

Its own outputs are not edits: the output folder and the preview PNG (``ignore``), and the
temporary siblings their atomic writes make (``.NAME.…``), are left out of the snapshot wherever
they lie — ``cd MyPack && enigma-pack watch . -o build --render preview.png`` rebuilds only when
the author saves. A change is built once the files have been still for ``settle`` seconds, so an
editor's several writes of one save make one rebuild.
"""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..build import build_pack
from ..core.diagnostics import Diagnostic, Diagnostics
from ..core.manifest import load
from ..manifest.build import build_manifest, dump
from ..pack import open_pack
from ..resolve.cache import BuildCache
from ..resolve.resolver import ResolvedPack, Selection
from .render import RenderFailure, RenderResult, load_scene, open_context, render_manifest

__all__ = ["WatchEvent", "Watcher"]


@dataclass
class WatchEvent:
    """One (re)build.

    Attributes:
        changed: Pack files that changed since the last build (empty for the first one).
        invalidated: Program keys whose sources may change.
        reflattened: Stages actually re-flattened (cache misses).
        diagnostics: The build's diagnostics, sorted.
        ok: The build had no errors.
        seconds: How long it took.
    """

    changed: list[str]
    invalidated: list[str]
    reflattened: int
    diagnostics: list[Diagnostic]
    ok: bool
    seconds: float


@dataclass
class Watcher:
    """Rebuilds ``pack`` into ``out`` (None: in memory only) as its files change.

    Attributes:
        pack: The pack folder (or its ``shaders/`` folder).
        out: Output folder, replaced atomically by every successful build.
        selection: Profile and options to build with.
        cache: Flattened stages kept between builds.
        ignore: Paths that are the watch's own outputs (files or folders), never edits.
        settle: Seconds the files must stay unchanged before a change is built.
        timeout: Seconds a step of the preview (the compile, each pass) may take; past it the
            preview fails with EP448 and the watch goes on (0: no limit, rendered in-process).
            The preview renders in a child process that lives across rebuilds
            (:class:`~enigma_pack.app.glworker.GLWorker`).
        resolved: The last pack that resolved (None before the first).
    """

    pack: Path
    out: Path | None = None
    selection: Selection | None = None
    cache: BuildCache = field(default_factory=lambda: BuildCache(incremental=True))
    ignore: list[Path] = field(default_factory=list)
    settle: float = 0.2
    timeout: float = 0.0
    resolved: ResolvedPack | None = field(default=None, init=False)
    _stamp: dict[str, tuple] = field(default_factory=dict, init=False, repr=False)
    _ctx: object = field(default=None, init=False, repr=False)  # GL context for compile(); False: none here
    _worker: object = field(default=None, init=False, repr=False)  # the preview's GLWorker (with a timeout)

    def root(self) -> Path:
        """The folder watched (the pack folder, above its `shaders/`)."""
        return self._root()

    def _root(self) -> Path:
        p = Path(self.pack)
        return p.parent if p.name == "shaders" and not (p / "shaders").is_dir() else p

    def _ignored(self) -> tuple[set[str], set[tuple[str, str]]]:
        """(absolute paths to skip, (folder, name prefix) pairs of their temporary siblings)."""
        paths = [p for p in [*self.ignore, self.out] if p is not None]
        exact = {os.path.abspath(p) for p in paths}
        prefixes = {(os.path.dirname(a), f".{os.path.basename(a)}.") for a in exact}
        return exact, prefixes

    def snapshot(self) -> dict[str, tuple]:
        """Pack-relative path -> (mtime, size) of every file under the pack folder, the watch's
        own outputs left out."""
        root = self._root()
        exact, prefixes = self._ignored()
        out: dict[str, tuple] = {}

        def skip(folder: str, name: str) -> bool:
            full = os.path.join(folder, name)
            return full in exact or any(folder == d and name.startswith(p) for d, p in prefixes)

        for dirpath, dirs, files in os.walk(os.path.abspath(root)):
            dirs[:] = [d for d in dirs if not skip(dirpath, d)]
            for f in files:
                if skip(dirpath, f):
                    continue
                full = os.path.join(dirpath, f)
                try:
                    st = os.stat(full)
                except OSError:
                    continue
                out[os.path.relpath(full, root).replace(os.sep, "/")] = (st.st_mtime_ns, st.st_size)
        return out

    def build(self, changed: list[str]) -> WatchEvent:
        t0 = time.perf_counter()
        before = self.resolved
        self.cache.stats.reset()
        result = build_pack(self.pack, self.out, self.selection, cache=self.cache)
        if result.resolved is not None:
            self.resolved = result.resolved
        if before is not None and changed:
            invalidated = sorted(before.invalidated(set(changed)))
        else:
            invalidated = sorted(getattr(self.resolved, "programs", {}) or {})
        return WatchEvent(
            changed=changed,
            invalidated=invalidated,
            reflattened=self.cache.stats.misses,
            diagnostics=result.diagnostics,
            ok=result.ok,
            seconds=time.perf_counter() - t0,
        )

    def start(self) -> WatchEvent:
        event = self.build([])
        # After the first build: the output it wrote (wherever it lies) is not an edit.
        self._stamp = self.snapshot()
        return event

    def poll(self) -> WatchEvent | None:
        """Build if anything changed since the last build (once the files are still), else None."""
        now = self.snapshot()
        if now == self._stamp:
            return None
        # Debounce: an editor's save is often several writes; build once they stop.
        deadline = time.monotonic() + max(2.0, self.settle * 10)
        while self.settle > 0 and time.monotonic() < deadline:
            time.sleep(self.settle)
            later = self.snapshot()
            if later == now:
                break
            now = later
        changed = sorted(k for k in set(now) | set(self._stamp) if now.get(k) != self._stamp.get(k))
        self._stamp = now
        return self.build(changed)

    def compile(self, keys: list[str]) -> list[Diagnostic]:
        """Compile programs ``keys`` of the last build through the GL driver (a build does not), so
        a GLSL error shows at its pack line on every save; every failing program's diagnostics,
        or one EP430 when there is no OpenGL here."""
        diags = Diagnostics()
        if self.resolved is None or not keys:
            return []
        if self._ctx is None:
            self._ctx = open_context(diags, quick=True)
            if self._ctx is None:
                self._ctx = False
                return diags.sorted()
        if self._ctx is False:
            return []
        # reason: the compiler loads moderngl; a watch that only builds never needs it.
        from enigma_runtime.programs import PipelineError, compile_program

        with tempfile.TemporaryDirectory(prefix="enigma-watch-") as tmp:
            if self.out is not None and (Path(self.out) / "manifest.json").is_file():
                # The successful build just wrote it: compile from there, not from a second copy.
                root = Path(self.out)
                records = load(root).get("programs") or {}
            else:
                root = Path(tmp) / "m"
                manifest = build_manifest(self.resolved, open_pack(self.pack).read_bytes)
                dump(manifest, root)
                records = manifest.data.get("programs") or {}
            for key in keys:
                if key not in records:
                    continue
                try:
                    program, _rewritten = compile_program(self._ctx, root, key, records[key])
                except PipelineError as exc:
                    diags.extend(exc.diagnostics() if hasattr(exc, "diagnostics") else [])
                    continue
                program.program.release()
        return diags.sorted()

    def preview(self, size: tuple[int, int]) -> RenderResult:
        """Render the default scene with the last resolved pack."""
        diags = Diagnostics()
        scene = load_scene(None, diags)
        if scene is None:
            return RenderResult(diagnostics=diags, failure=RenderFailure.NO_SCENE)
        with tempfile.TemporaryDirectory(prefix="enigma-watch-") as tmp:
            manifest = build_manifest(self.resolved, open_pack(self.pack).read_bytes)
            dump(manifest, Path(tmp) / "m")
            if not self.timeout:
                return render_manifest(Path(tmp) / "m", scene, size)
            if self._worker is None:
                # reason: only a preview under a limit needs the worker module.
                from .glworker import GLWorker

                self._worker = GLWorker(quick=True)
            return self._worker.render_frame(load(Path(tmp) / "m"), Path(tmp) / "m", scene, size, self.timeout)

    def close(self) -> None:
        """End the preview's child process and release the compile context."""
        if self._worker is not None:
            self._worker.close()
            self._worker = None
        if self._ctx:
            self._ctx.release()
            self._ctx = None
