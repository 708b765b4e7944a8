"""`enigma-pack watch`: rebuild only what an edit invalidates (through the include DAG), re-render.

A :class:`Watcher` polls the pack's files (stat signatures, no extra dependency), and on a change
rebuilds with a :class:`~enigma_pack.resolve.cache.BuildCache`: flattened stages whose include closure
did not change are reused, so touching one shared header re-flattens exactly its dependants.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from .build import build_pack
from .resolve.cache import BuildCache


@dataclass
class WatchEvent:
    changed: list[str]
    invalidated: list[str]  # program keys whose sources may change
    reflattened: int  # stages actually re-flattened (cache misses)
    diagnostics: list
    ok: bool
    seconds: float
    rendered: Path | None = None


@dataclass
class Watcher:
    pack: Path
    out: Path | None = None
    selection: object | None = None
    cache: BuildCache = field(default_factory=BuildCache)
    _stamp: dict[str, tuple] = field(default_factory=dict)
    _resolved: object | None = None

    def _root(self) -> Path:
        p = Path(self.pack)
        return p.parent if p.name == "shaders" and not (p / "shaders").is_dir() else p

    def snapshot(self) -> dict[str, tuple]:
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
        before = self._resolved
        self.cache.stats.reset()
        result = build_pack(self.pack, self.out, self.selection, cache=self.cache)
        if result.resolved is not None:
            self._resolved = result.resolved
        if before is not None and changed:
            invalidated = sorted(before.invalidated(set(changed)))
        else:
            invalidated = sorted(getattr(self._resolved, "programs", {}) or {})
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
