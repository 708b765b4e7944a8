"""Whole-or-nothing outputs: a file filled beside its target and renamed over it, and a complete folder
swapped in for an old one. Plain standard library, for the compiler (manifest output), the runtime
(PNGs) and the app layer (check reports, goldens) alike.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["replace_dir", "write_atomic"]


def write_atomic(path: str | os.PathLike, write: Callable[[str], object]) -> Path:
    """Create ``path`` whole or not at all: ``write(tmp_path)`` fills a temp file beside it, which
    then replaces ``path`` by a rename (an interrupted write never leaves half a file)."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix or ".tmp", dir=target.parent)
    os.close(fd)
    try:
        write(tmp)
        # mkstemp creates the file 0600; an output is an ordinary file (0666 & ~umask).
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def replace_dir(staging: str | os.PathLike, target: str | os.PathLike) -> None:
    """Replace the folder ``target`` by the complete folder ``staging`` (same file system): the old
    folder is renamed aside first and deleted only once the new one is in place; if moving the new
    one in fails, the old one is put back and the error raised (``staging`` is then left as it was)."""
    target = Path(target).absolute()
    old = None
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
        os.rmdir(old)
        os.replace(target, old)
    try:
        os.replace(staging, target)
    except OSError:
        if old is not None:
            os.replace(old, target)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
