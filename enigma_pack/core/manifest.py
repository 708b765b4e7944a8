"""The manifest on disk: its schema version, its deterministic JSON text, and reading it back.

A manifest folder (``manifest.json``, ``programs/``, copied assets) is the only thing the compiler hands
the runtime, so both sides read and write it through this module: ``enigma-pack build`` dumps it, the
runtime and every service load it. The JSON Schema it follows ships as
``enigma_pack/manifest/manifest.schema.json``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

__all__ = ["SCHEMA_VERSION", "ManifestError", "dumps", "load"]

#: Bumped on any change a consumer (the runtime, another engine) must know about.
SCHEMA_VERSION = "1"


class ManifestError(ValueError):
    """A manifest that cannot be read: not JSON, or written for another schema version."""


def _default(o):
    if isinstance(o, (set, frozenset)):
        return sorted(o)
    if isinstance(o, tuple):
        return list(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def dumps(data: dict) -> str:
    """Deterministic JSON with ``schema_version`` first and every other key sorted.

    Examples:
        >>> dumps({"passes": [], "schema_version": "1"}).splitlines()[1]
        '  "schema_version": "1",'
    """
    ordered = {"schema_version": data["schema_version"]}
    for k in sorted(data):
        if k != "schema_version":
            ordered[k] = data[k]
    return json.dumps(ordered, indent=2, sort_keys=False, ensure_ascii=False, default=_default) + "\n"


def load(path: str | os.PathLike) -> dict:
    """Read a manifest (a ``manifest.json`` path or its folder) and check its schema version.

    Raises:
        ManifestError: The file is not JSON or has another ``schema_version``.
        OSError: The file cannot be read.
    """
    p = Path(path)
    if p.is_dir():
        p = p / "manifest.json"
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ManifestError(f"`{p}` is not a manifest: {exc}") from None
    if not isinstance(data, dict) or data.get("schema_version") != SCHEMA_VERSION:
        found = data.get("schema_version") if isinstance(data, dict) else None
        raise ManifestError(f"manifest schema {found!r} is not {SCHEMA_VERSION!r}")
    return data
