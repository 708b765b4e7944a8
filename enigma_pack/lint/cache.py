"""Cache of driver results keyed by the content hash of the prepared sources and the driver identity.

Re-linting an unchanged pack compiles nothing: every program's result (logs included, so warnings are
reported again) comes from the cache. Entries are small JSON files under
``$ENIGMA_PACK_CACHE`` or ``$XDG_CACHE_HOME/enigma-pack`` (default ``~/.cache/enigma-pack``).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from ..core.store import default_cache_dir

__all__ = ["CACHE_VERSION", "DriverCache", "default_cache_dir"]

CACHE_VERSION = "1"


@dataclass
class DriverCache:
    root: Path | None = None
    enabled: bool = True
    hits: int = 0
    misses: int = 0
    _memory: dict[str, dict] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.root is None:
            self.root = default_cache_dir()
        self.root = Path(self.root) / "driver"

    @staticmethod
    def key(identity: str, stages: Mapping[str, str], flags: str = "") -> str:
        h = hashlib.sha256()
        for part in (CACHE_VERSION, identity, flags):
            h.update(part.encode())
            h.update(b"\0")
        for stage in sorted(stages):
            h.update(stage.encode() + b"\0" + stages[stage].encode("utf-8") + b"\0")
        return h.hexdigest()

    def get(self, key: str) -> dict | None:
        if not self.enabled:
            return None
        if key in self._memory:
            return self._memory[key]
        p = self.root / key[:2] / f"{key}.json"
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        self._memory[key] = data
        return data

    def put(self, key: str, value: dict) -> None:
        self._memory[key] = value
        if not self.enabled:
            return
        folder = self.root / key[:2]
        try:
            folder.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                json.dump(value, fh)
            os.replace(tmp, folder / f"{key}.json")
        except OSError:
            pass  # a read-only cache folder only costs time
