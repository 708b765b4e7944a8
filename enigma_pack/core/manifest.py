"""The manifest on disk: its schema version, its deterministic JSON text, and reading it back.

A manifest folder (``manifest.json``, ``programs/``, copied assets) is the only thing the compiler hands
the runtime, so both sides read and write it through this module: ``enigma-pack build`` dumps it, the
runtime and every service load it. The JSON Schema it follows ships as
``enigma_pack/manifest/manifest.schema.json``.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

__all__ = ["SCHEMA_VERSION", "ManifestError", "dumps", "load", "normalise"]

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


def normalise(data: dict) -> dict:
    """Plain JSON data: tuples as lists, sets as sorted lists, keys as strings sorted at every level
    (list orders are kept: passes are frame order).

    Examples:
        >>> normalise({"b": (1, {3, 2}), "a": {"d": 1, 2: None}})
        {'a': {'2': None, 'd': 1}, 'b': [1, [2, 3]]}
    """
    plain = json.loads(json.dumps(data, ensure_ascii=False, default=_default))
    return json.loads(json.dumps(plain, ensure_ascii=False, sort_keys=True))


def dumps(data: dict) -> str:
    """Deterministic JSON with ``schema_version`` first and every other key sorted.

    The text is exactly ``json.dumps(..., indent=2, ensure_ascii=False)``'s (a test holds the two
    equal), written by :func:`_encode`: the standard library falls back to its pure-Python encoder
    whenever ``indent`` is set, and a large pack's manifest has millions of values.

    Examples:
        >>> dumps({"passes": [], "schema_version": "1"}).splitlines()[1]
        '  "schema_version": "1",'
    """
    ordered = {"schema_version": data["schema_version"]}
    for k in sorted(data):
        if k != "schema_version":
            ordered[k] = data[k]
    parts: list[str] = []
    _encode(ordered, "\n", parts)
    parts.append("\n")
    return "".join(parts)


_string = json.encoder.encode_basestring  # the C implementation where there is one


def _scalar(o) -> str | None:
    """JSON text of a scalar, None for anything else (json's rules: bool before int, NaN as NaN)."""
    if isinstance(o, str):
        return _string(o)
    if o is None:
        return "null"
    if o is True:
        return "true"
    if o is False:
        return "false"
    if isinstance(o, int):
        return int.__repr__(o)
    if isinstance(o, float):
        if math.isnan(o):
            return "NaN"
        if math.isinf(o):
            return "Infinity" if o > 0 else "-Infinity"
        return float.__repr__(o)
    return None


def _key(k) -> str:
    if isinstance(k, str):
        return _string(k)
    text = _scalar(k)
    if text is None:
        raise TypeError(f"keys must be str, int, float, bool or None, not {type(k).__name__}")
    return text if text.startswith('"') else _string(text)


def _int_rows(rows) -> bool:
    """Whether every row is a list or tuple of plain ints (not bools)."""
    for row in rows:
        for v in row:
            if type(v) is not int:
                return False
    return True


def _encode(o, newline: str, parts: list[str]) -> None:
    """Append the indented JSON text of ``o``; ``newline`` is the newline plus the current indent."""
    text = _scalar(o)
    if text is not None:
        parts.append(text)
        return
    if isinstance(o, (list, tuple)):
        if not o:
            parts.append("[]")
            return
        inner = newline + "  "
        kinds = set(map(type, o))
        if len(kinds) == 1 and (int in kinds or str in kinds):
            # The common leaves (source-map segments, file lists) in one join.
            items = map(int.__repr__ if int in kinds else _string, o)
            parts.append("[" + inner + ("," + inner).join(items) + newline + "]")
            return
        if kinds <= {tuple, list} and _int_rows(o):
            # A source map's segments: many short rows of ints, in one join (not a call per row).
            cell = inner + "  "
            rows = ("[" + cell + ("," + cell).join(map(int.__repr__, row)) + inner + "]" if row else "[]" for row in o)
            parts.append("[" + inner + ("," + inner).join(rows) + newline + "]")
            return
        sep = "[" + inner
        for v in o:
            parts.append(sep)
            sep = "," + inner
            _encode(v, inner, parts)
        parts.append(newline + "]")
        return
    if isinstance(o, dict):
        if not o:
            parts.append("{}")
            return
        inner = newline + "  "
        sep = "{" + inner
        for k, v in o.items():
            parts.append(sep)
            sep = "," + inner
            parts.append(_key(k))
            parts.append(": ")
            _encode(v, inner, parts)
        parts.append(newline + "}")
        return
    _encode(_default(o), newline, parts)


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
