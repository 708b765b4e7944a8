"""`enigma-pack watch`: edits to a pack turn into rebuilds of only what they invalidate (through the
include DAG), and into preview renders.

A :class:`Watcher` polls the pack's files (stat signatures, no extra dependency), and on a change
rebuilds with a :class:`~enigma_pack.resolve.cache.BuildCache`: flattened stages whose include closure
did not change are reused, so touching one shared header re-flattens exactly its dependants.
"""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..build import build_pack
from ..core.diagnostics import Diagnostic, Diagnostics
from ..manifest.build import build_manifest, dump
from ..pack import open_pack
from ..resolve.cache import BuildCache
from ..resolve.resolver import ResolvedPack, Selection
from .render import RenderFailure, RenderResult, load_scene, render_manifest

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
        resolved: The last pack that resolved (None before the first).
    """

    pack: Path
    out: Path | None = None
    selection: Selection | None = None
    cache: BuildCache = field(default_factory=BuildCache)
    resolved: ResolvedPack | None = field(default=None, init=False)
    _stamp: dict[str, tuple] = field(default_factory=dict, init=False, repr=False)

    def _root(self) -> Path:
        p = Path(self.pack)
        return p.parent if p.name == "shaders" and not (p / "shaders").is_dir() else p

    def snapshot(self) -> dict[str, tuple]:
        """Pack-relative path -> (mtime, size) of every file under the pack folder."""
        root = self._root()
        out: dict[str, tuple] = {}
        for dirpath, _dirs, files in os.walk(root):
            for f in files:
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
        self._stamp = self.snapshot()
        return self.build([])

    def poll(self) -> WatchEvent | None:
        now = self.snapshot()
        changed = sorted(k for k in set(now) | set(self._stamp) if now.get(k) != self._stamp.get(k))
        if not changed:
            return None
        self._stamp = now
        return self.build(changed)

    def preview(self, size: tuple[int, int]) -> RenderResult:
        """Render the default scene with the last resolved pack."""
        diags = Diagnostics()
        scene = load_scene(None, diags)
        if scene is None:
            return RenderResult(diagnostics=diags, failure=RenderFailure.NO_SCENE)
        with tempfile.TemporaryDirectory(prefix="enigma-watch-") as tmp:
            dump(build_manifest(self.resolved, open_pack(self.pack).read_bytes), Path(tmp) / "m")
            return render_manifest(Path(tmp) / "m", scene, size)
