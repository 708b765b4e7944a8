"""A build cache for incremental rebuilds (``watch``, warm builds): file reads and flattened stages.

A flattened stage is reused when its entry, stage, include mode, option values and the content hash
of every file in its include closure are unchanged, so touching one shared header re-flattens exactly
the programs whose closure contains it. Diagnostics produced while computing a cached value are stored
with it and replayed on a hit, so a warm build reports exactly what a cold one does.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Callable

from ..core.diagnostics import Diagnostic, Diagnostics


@dataclass
class CacheStats:
    hits: int = 0
    misses: int = 0

    def reset(self) -> None:
        self.hits = self.misses = 0


@dataclass
class BuildCache:
    files: dict[str, tuple[tuple, str]] = field(default_factory=dict)
    values: dict[tuple, tuple[Any, list[Diagnostic]]] = field(default_factory=dict)
    stats: CacheStats = field(default_factory=CacheStats)
    engine_source: Any = None  # the engine pack's source (a DirSource), opened once per cache

    def engine(self, open_engine: Callable[[], Any]) -> Any:
        """The engine pack's source: ``open_engine()`` on the first call, the same object afterwards."""
        if self.engine_source is None:
            self.engine_source = open_engine()
        return self.engine_source

    def read_text(self, source, path: str, encoding: str, read: Callable[[], str]) -> str:
        """Text of ``path``, re-read only when its stat signature changed (folders) — archives are
        immutable while open, so their entries are cached by name."""
        root = getattr(source, "root", None)
        key = (id(source), path, encoding)
        sig: tuple = ()
        if root is not None and not path.startswith("engine:"):
            try:
                st = os.stat(os.path.join(root, path))
                sig = (st.st_mtime_ns, st.st_size, st.st_ino)
            except OSError:
                sig = ("missing",)
        hit = self.files.get(key)
        if hit is not None and hit[0] == sig and sig != ("missing",):
            return hit[1]
        text = read()
        self.files[key] = (sig, text)
        return text

    def memo(self, key: tuple, diags: Diagnostics, compute: Callable[[Diagnostics], Any]) -> Any:
        hit = self.values.get(key)
        if hit is not None:
            self.stats.hits += 1
            diags.extend(hit[1])
            return hit[0]
        self.stats.misses += 1
        local = Diagnostics()
        value = compute(local)
        items = list(local)
        diags.extend(items)
        self.values[key] = (value, items)
        return value
