"""Whole-or-nothing outputs: a file filled beside its target and renamed over it, and a complete folder
swapped in for an old one. Plain standard library, for the compiler (manifest output), the runtime
(PNGs) and the app layer (check reports, goldens) alike.
"""

from __future__ import annotations

import errno
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

__all__ = ["recover_dir", "replace_dir", "staging_dir", "write_atomic"]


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


_AT_FDCWD = -100
_RENAME_EXCHANGE = 2
_renameat2 = None  # (libc's renameat2, get_errno), looked up on first use (False: there is none)


def _exchange(a: Path, b: Path) -> bool:
    """Swap the paths ``a`` and ``b`` in one atomic step (Linux ``renameat2(RENAME_EXCHANGE)``);
    False where the system or the file system cannot (the caller then renames in two steps)."""
    global _renameat2
    if _renameat2 is None:
        _renameat2 = False
        if sys.platform.startswith("linux"):
            # reason: ctypes only where the exchange is tried (Linux), once per process.
            import ctypes

            try:
                fn = ctypes.CDLL(None, use_errno=True).renameat2
                fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
                fn.restype = ctypes.c_int
                _renameat2 = (fn, ctypes.get_errno)
            except (OSError, AttributeError):
                pass
    if not _renameat2:
        return False
    fn, get_errno = _renameat2
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _siblings(target: Path, kind: str) -> list[Path]:
    """``target``'s leftovers of kind ``tmp`` (a staging folder) or ``old`` (a folder renamed aside)."""
    try:
        names = os.listdir(target.parent)
    except OSError:
        return []
    prefix = f".{target.name}.{kind}-"
    return [target.parent / n for n in names if n.startswith(prefix)]


def staging_dir(target: str | os.PathLike) -> Path:
    """A new empty folder beside ``target`` to fill and hand to :func:`replace_dir`; its name holds
    this process's id, so :func:`recover_dir` can tell a dead writer's leftovers from a live one's."""
    target = Path(target).absolute()
    folder = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-{os.getpid()}-", dir=target.parent))
    # mkdtemp makes the folder 0700; an output is an ordinary folder (0777 & ~umask).
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(folder, 0o777 & ~umask)
    return folder


def _writer_alive(p: Path) -> bool:
    """Whether the process that made staging folder ``p`` (``.NAME.tmp-PID-…``) still runs."""
    pid_text = p.name.rsplit(".tmp-", 1)[-1].split("-", 1)[0]
    if not pid_text.isdigit():
        return True  # not ours to judge by its name: judged by its age
    try:
        os.kill(int(pid_text), 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True  # alive, another user's
    return True


def recover_dir(target: str | os.PathLike, stale_s: float = 3600.0) -> None:
    """Undo what a killed :func:`replace_dir` or writer left beside ``target``: where ``target`` is
    missing but the old folder the two-step fallback renamed aside is still there (killed between
    its steps), put the old one back; delete staging folders whose writer is dead, and any leftover
    untouched for ``stale_s`` seconds."""
    target = Path(target).absolute()
    olds = sorted(_siblings(target, "old"), key=lambda p: p.stat().st_mtime if p.exists() else 0)
    if not target.exists() and olds:
        try:
            os.replace(olds.pop(), target)
        except OSError:
            pass
    now = time.time()
    for p in olds:
        try:
            if now - p.stat().st_mtime > stale_s:
                shutil.rmtree(p, ignore_errors=True)
        except OSError:
            pass
    for p in _siblings(target, "tmp"):
        try:
            if not _writer_alive(p) or now - p.stat().st_mtime > stale_s:
                shutil.rmtree(p, ignore_errors=True)
        except OSError:
            pass


def replace_dir(staging: str | os.PathLike, target: str | os.PathLike) -> None:
    """Replace the folder ``target`` by the complete folder ``staging`` (same file system).

    On Linux the two are swapped in one atomic step (``renameat2(RENAME_EXCHANGE)``) and the old
    folder, now at ``staging``, is deleted: a kill at any moment leaves ``target`` whole — the old
    build or the new one — and of two writers racing for ``target`` the last one's folder stays, whole.
    Elsewhere the old folder is renamed aside first and deleted once the new one is in place; if
    moving the new one in fails, the old one is put back and the error raised (``staging`` then left
    as it was), and a kill between the two renames is undone by :func:`recover_dir` on the next write.
    """
    target = Path(target).absolute()
    staging = Path(staging)
    for _attempt in range(8):
        if target.exists():
            if _exchange(staging, target):
                shutil.rmtree(staging, ignore_errors=True)
                return
            break
        try:
            os.rename(staging, target)  # no target: a plain rename (fails if another writer made one)
            return
        except OSError as exc:
            if exc.errno not in (errno.EEXIST, errno.ENOTEMPTY):
                raise
    # The two-step fallback: the old folder aside, the new one in. Another writer may land its own
    # folder in between: then that one goes aside too and this one is tried again.
    olds: list[Path] = []
    try:
        for _attempt in range(8):
            if target.exists():
                old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
                os.rmdir(old)
                try:
                    os.replace(target, old)
                    olds.append(old)
                except FileNotFoundError:
                    pass  # another writer moved it first
            try:
                os.rename(staging, target)
                break
            except OSError as exc:
                if exc.errno not in (errno.EEXIST, errno.ENOTEMPTY):
                    raise
        else:
            raise OSError(errno.EBUSY, "other writers kept replacing the folder", str(target))
    except BaseException:
        if olds and not target.exists():
            os.replace(olds.pop(), target)  # the newest old folder back where it was
        raise
    finally:
        for old in olds:
            if old.exists():
                shutil.rmtree(old, ignore_errors=True)
