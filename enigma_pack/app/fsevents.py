"""File-system events for `enigma-pack watch`: wake on an edit instead of on a timer.

:class:`FolderEvents` watches a folder tree through Linux's inotify (``ctypes`` over libc; no extra
dependency): :meth:`FolderEvents.wait` returns as soon as a file under it is written, created,
removed or renamed — or after ``timeout`` seconds — and new sub-folders are watched as they appear.
Where inotify is not available (another OS, a limit reached) ``available`` is False and ``wait``
just sleeps out its timeout, so the watch falls back to polling at its interval. What changed is
still decided by :meth:`enigma_pack.app.watch.Watcher.poll` (stat signatures): an event only says
*when* to look.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import errno
import os
import select
import struct
import time
from pathlib import Path

__all__ = ["FolderEvents"]

_IN_MODIFY, _IN_ATTRIB, _IN_CLOSE_WRITE = 0x2, 0x4, 0x8
_IN_MOVED_FROM, _IN_MOVED_TO, _IN_CREATE, _IN_DELETE = 0x40, 0x80, 0x100, 0x200
_IN_DELETE_SELF, _IN_ISDIR, _IN_NONBLOCK, _IN_CLOEXEC = 0x400, 0x40000000, 0o4000, 0o2000000
_MASK = (_IN_MODIFY | _IN_ATTRIB | _IN_CLOSE_WRITE | _IN_MOVED_FROM | _IN_MOVED_TO | _IN_CREATE
         | _IN_DELETE | _IN_DELETE_SELF)
_EVENT = struct.Struct("iIII")  # wd, mask, cookie, len (then len bytes of name)


class FolderEvents:
    """inotify on every folder under ``root`` (see the module docstring).

    Attributes:
        available: Whether events come from inotify (else :meth:`wait` only sleeps).
    """

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self.available = False
        self._fd = -1
        self._dirs: dict[int, str] = {}
        path = ctypes.util.find_library("c")
        if path is None or not hasattr(select, "poll"):
            return
        try:
            libc = ctypes.CDLL(path, use_errno=True)
            self._add = libc.inotify_add_watch
            self._add.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_uint32]
            fd = libc.inotify_init1(_IN_NONBLOCK | _IN_CLOEXEC)
        except (OSError, AttributeError):
            return
        if fd < 0:
            return
        self._fd = fd
        self.available = True
        for folder, _dirs, _files in os.walk(self.root):
            self._watch(folder)

    def _watch(self, folder: str) -> None:
        wd = self._add(self._fd, os.fsencode(folder), _MASK)
        if wd < 0:
            if ctypes.get_errno() == errno.ENOSPC:  # the user's watch limit: fall back to the timer
                self.close()
            return
        self._dirs[wd] = folder

    def wait(self, timeout: float) -> bool:
        """Block until something under the folder changes (True) or ``timeout`` seconds pass (False)."""
        if not self.available:
            time.sleep(timeout)
            return False
        poller = select.poll()
        poller.register(self._fd, select.POLLIN)
        if not poller.poll(max(0, int(timeout * 1000))):
            return False
        self._drain()
        return True

    def _drain(self) -> None:
        while True:
            try:
                data = os.read(self._fd, 65536)
            except BlockingIOError:
                return
            except OSError:
                return
            offset = 0
            while offset + _EVENT.size <= len(data):
                wd, mask, _cookie, length = _EVENT.unpack_from(data, offset)
                name = data[offset + _EVENT.size: offset + _EVENT.size + length].rstrip(b"\0")
                offset += _EVENT.size + length
                if mask & _IN_ISDIR and mask & (_IN_CREATE | _IN_MOVED_TO) and wd in self._dirs:
                    new = os.path.join(self._dirs[wd], os.fsdecode(name))
                    for folder, _dirs, _files in os.walk(new):
                        self._watch(folder)

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
        self._fd = -1
        self.available = False
