"""A content-addressed, checksummed, size-bounded store of cache entries on disk.

Every cache that outlives a process (the build cache, lint's driver results) keeps its entries here,
under ``$ENIGMA_PACK_CACHE`` or ``$XDG_CACHE_HOME/enigma-pack`` (default ``~/.cache/enigma-pack``),
one folder per namespace and format version (``build-3/``), so an upgrade that changes what an
entry holds never reads an old one.

- **Keys** are hex digests of what the value depends on (:func:`digest`); the caller decides what.
- **Entries** are one file each: a header with the body's CRC-32 and length, then the body (the
  payload, zlib-compressed in stores of many small entries, raw where read speed matters more). A truncated, corrupted or foreign file fails the check and reads as a miss
  (and is removed), so a kill mid-write or a damaged disk costs a rebuild, never a wrong result.
- **Concurrent runs** are safe: an entry is written to a temporary file in its folder and renamed
  into place (atomic on POSIX), so readers see the old entry, the new one or none.
- **Bounded**: after a batch of writes the store evicts least-recently-used entries (a hit refreshes the
  file's mtime) once it is over ``max_bytes`` (``$ENIGMA_PACK_CACHE_MAX_MB``, default 1024 MB), down to
  80 % of it so the next scan is far off. Listing every entry costs ~0.1 s per 10,000, so it is not
  done after every build: a ledger (``.usage``: the bytes found at the last scan plus what writers
  added since) says when the bound is near, and a scan happens then, or a day after the last one
  (the ledger is approximate under concurrent writers; the daily scan sets it right).
- A cache folder that cannot be written (read-only home, full disk) only costs time.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
import time
import zlib
from pathlib import Path

__all__ = ["Store", "cache_disabled", "default_cache_dir", "digest", "files_fingerprint"]

_MAGIC = b"ENIGMA-STORE 2 "
_DEFAULT_MAX_MB = 1024


def default_cache_dir() -> Path:
    """The user's cache folder for enigma-pack (``$ENIGMA_PACK_CACHE`` wins over the XDG default)."""
    if os.environ.get("ENIGMA_PACK_CACHE"):
        return Path(os.environ["ENIGMA_PACK_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "enigma-pack"


def cache_disabled() -> bool:
    """Whether ``$ENIGMA_PACK_NO_CACHE`` turns every on-disk cache off (any value but ``""``/``0``)."""
    return os.environ.get("ENIGMA_PACK_NO_CACHE", "") not in ("", "0")


def files_fingerprint(*folders: Path, suffixes: tuple[str, ...],
                      skip: tuple[str, ...] = ("__pycache__",)) -> str:
    """A digest of the relative path, size and mtime of every file under ``folders`` whose name ends
    in one of ``suffixes`` (subfolders named in ``skip`` left out): what cache keys use to stand
    for "this code", so an upgrade or an edit of a checkout never reuses old entries. Stat only.
    """
    parts: list[str] = []
    for base in folders:
        for dirpath, dirnames, filenames in os.walk(base):
            dirnames[:] = sorted(d for d in dirnames if d not in skip)
            for name in sorted(filenames):
                if name.endswith(suffixes):
                    full = os.path.join(dirpath, name)
                    st = os.stat(full)
                    parts.append(f"{os.path.relpath(full, base)}\0{st.st_size}\0{st.st_mtime_ns}")
    return digest(*parts)


def digest(*parts: str | bytes) -> str:
    """SHA-256 hex digest of ``parts``, each length-prefixed (so ``("ab", "c")`` ≠ ``("a", "bc")``).

    Examples:
        >>> digest("ab", "c") != digest("a", "bc")
        True
        >>> len(digest(b"x"))
        64
    """
    h = hashlib.sha256()
    for part in parts:
        data = part.encode("utf-8", "surrogateescape") if isinstance(part, str) else part
        h.update(len(data).to_bytes(8, "little"))
        h.update(data)
    return h.hexdigest()


class Store:
    """One namespace of entries (``root/<namespace>-<version>/<2 hex>/<key>``).

    Attributes:
        hits, misses, corrupt: Counts since creation (``corrupt``: entries found damaged and removed).
    """

    def __init__(self, namespace: str, version: str, root: Path | None = None,
                 max_bytes: int | None = None, enabled: bool = True, compress: bool = True) -> None:
        self.folder = Path(root if root is not None else default_cache_dir()) / f"{namespace}-{version}"
        if max_bytes is None:
            try:
                max_bytes = int(float(os.environ.get("ENIGMA_PACK_CACHE_MAX_MB", _DEFAULT_MAX_MB)) * 1024 * 1024)
            except ValueError:
                max_bytes = _DEFAULT_MAX_MB * 1024 * 1024
        self.max_bytes = max_bytes
        self.enabled = enabled
        self.compress = compress
        self.hits = self.misses = self.corrupt = 0
        self._written = 0  # bytes this instance wrote since its last evict()

    def path(self, key: str) -> Path:
        return self.folder / key[:2] / key

    def get(self, key: str) -> bytes | None:
        """The payload stored under ``key``, or None (absent, damaged, or the store is off)."""
        if not self.enabled:
            return None
        p = self.path(key)
        try:
            with open(p, "rb") as fh:
                blob = fh.read()
        except OSError:
            self.misses += 1
            return None
        payload = _unwrap(blob)
        if payload is None:
            self.corrupt += 1
            self.misses += 1
            try:
                p.unlink()
            except OSError:
                pass
            return None
        self.hits += 1
        try:
            os.utime(p)  # least recently used goes first
        except OSError:
            pass
        return payload

    def get_object(self, key: str, kind: type | tuple = object):
        """The pickled object stored under ``key`` when it is a ``kind``, else None (a miss).

        Entries are pickles of enigma-pack's own records, written by :meth:`put_object`.
        """
        payload = self.get(key)
        if payload is None:
            return None
        try:
            obj = pickle.loads(payload)
        except Exception:  # noqa: BLE001 - a checksummed entry this code cannot read: a miss
            return None
        return obj if isinstance(obj, kind) else None

    def put_object(self, key: str, obj) -> bool:
        """:meth:`put` of ``obj`` pickled."""
        return self.put(key, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))

    def put(self, key: str, payload: bytes) -> bool:
        """Store ``payload`` under ``key`` atomically; False when the folder cannot be written.

        Does not evict: the owner calls :meth:`evict` once after a batch of writes.
        """
        if not self.enabled:
            return False
        p = self.path(key)
        try:
            p.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=".", suffix=".tmp")
            try:
                blob = _wrap(payload, self.compress)
                with os.fdopen(fd, "wb") as fh:
                    fh.write(blob)
                os.replace(tmp, p)
                self._written += len(blob)
            except BaseException:
                try:
                    os.unlink(tmp)
                except OSError:
                    pass
                raise
        except OSError:
            return False
        return True

    def entries(self) -> list[tuple[float, int, Path]]:
        """(mtime, size, path) of every entry, oldest first (temporary files of live writers excluded)."""
        out = []
        try:
            subdirs = list(os.scandir(self.folder))
        except OSError:
            return []
        for sub in subdirs:
            if not sub.is_dir(follow_symlinks=False):
                continue
            try:
                for e in os.scandir(sub.path):
                    if e.name.startswith("."):
                        continue
                    try:
                        st = e.stat(follow_symlinks=False)
                    except OSError:
                        continue
                    out.append((st.st_mtime, st.st_size, Path(e.path)))
            except OSError:
                continue
        out.sort()
        return out

    #: A scan evicts down to this share of ``max_bytes``; the ledger is trusted for this long.
    LOW_WATER = 0.8
    LEDGER_TTL_S = 86400.0

    def evict(self, force: bool = False) -> int:
        """After a batch of writes: when the ledger says the store may be over ``max_bytes`` (or its
        last scan is a day old, or ``force``), list every entry and remove least-recently-used ones
        down to ``LOW_WATER`` of the bound; returns how many went. Otherwise only the ledger moves."""
        if not self.enabled or (self._written == 0 and not force):
            return 0
        ledger = self.folder / ".usage"
        now = time.time()
        if not force:
            try:
                total_s, scanned_s = ledger.read_text().split()
                total, scanned = int(total_s), float(scanned_s)
            except (OSError, ValueError):
                total = scanned = None
            if total is not None and 0 <= now - scanned < self.LEDGER_TTL_S and total + self._written <= self.max_bytes:
                self._write_ledger(total + self._written, scanned)
                self._written = 0
                return 0
        entries = self.entries()
        total = sum(size for _, size, _ in entries)
        removed = 0
        if total > self.max_bytes:
            target = int(self.max_bytes * self.LOW_WATER)
            for _, size, p in entries:
                if total <= target:
                    break
                try:
                    p.unlink()
                except OSError:
                    continue
                total -= size
                removed += 1
        self._sweep_temporaries()
        self._write_ledger(total, now)
        self._written = 0
        return removed

    def _write_ledger(self, total: int, scanned: float) -> None:
        ledger = self.folder / ".usage"
        try:
            fd, tmp = tempfile.mkstemp(dir=self.folder, prefix=".usage.", suffix=".tmp")
            with os.fdopen(fd, "w") as fh:
                fh.write(f"{total} {scanned!r}\n")
            os.replace(tmp, ledger)
        except OSError:
            pass

    def _sweep_temporaries(self, older_than_s: float = 3600.0) -> None:
        """Temporary files a killed writer left behind (never a live writer's: those are fresh)."""
        now = time.time()
        try:
            subdirs = [s.path for s in os.scandir(self.folder) if s.is_dir(follow_symlinks=False)]
        except OSError:
            return
        for sub in [str(self.folder), *subdirs]:  # the folder itself: the ledger's temporaries
            try:
                for e in os.scandir(sub):
                    if e.name.startswith(".") and e.name.endswith(".tmp"):
                        try:
                            if now - e.stat(follow_symlinks=False).st_mtime > older_than_s:
                                os.unlink(e.path)
                        except OSError:
                            pass
            except OSError:
                continue


def _wrap(payload: bytes, compress: bool) -> bytes:
    body = zlib.compress(payload, 1) if compress else payload
    kind = b"z" if compress else b"r"
    header = _MAGIC + kind + b" " + b"%08x" % zlib.crc32(body) + b" " + str(len(body)).encode() + b"\n"
    return header + body


def _unwrap(blob: bytes) -> bytes | None:
    """The payload of a stored entry, or None when the entry fails its checks."""
    if not blob.startswith(_MAGIC):
        return None
    end = blob.find(b"\n", 0, 256)
    if end < 0:
        return None
    try:
        kind, checksum, length = blob[len(_MAGIC):end].split(b" ")
        body = blob[end + 1:]
        if kind not in (b"z", b"r") or int(length) != len(body) or b"%08x" % zlib.crc32(body) != checksum:
            return None
        return zlib.decompress(body) if kind == b"z" else body
    except (ValueError, zlib.error):
        return None
