"""Map a line of a flattened program back to the pack file and line it came from.

A stage's source map (written by ``enigma-pack build`` into the manifest) is ``files`` (pack paths,
``files[0]`` is ``"<generated>"``) plus ``segments``: sorted ``[generated_line, file_id, source_line]``
triples, each starting a run of consecutive lines of one file.
"""

from __future__ import annotations

import bisect
from typing import Mapping


def map_line(source_map: Mapping | None, generated_line: int) -> tuple[str, int] | None:
    """Map a 1-based line of a flattened file back to (pack path, line), or None outside the map.

    Examples:
        >>> sm = {"files": ["<generated>", "shaders/a.fsh"], "segments": [[1, 1, 1], [3, 1, 7]]}
        >>> map_line(sm, 2), map_line(sm, 4), map_line(sm, 0), map_line(None, 4)
        (('shaders/a.fsh', 2), ('shaders/a.fsh', 8), None, None)
    """
    if not source_map:
        return None
    segs = source_map.get("segments") or []
    i = bisect.bisect_right(segs, generated_line, key=lambda s: s[0]) - 1
    if i < 0:
        return None
    generated, file_id, line = segs[i]
    files = source_map.get("files") or []
    if not 0 <= file_id < len(files):
        return None
    return files[file_id], line + (generated_line - generated)
