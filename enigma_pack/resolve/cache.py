"""The build cache: in memory for ``watch``, on disk across runs, in two tiers.

**Flattened stages** (:class:`BuildCache`). A stage is reused when its entry, stage, include mode,
the macros it starts with, the option values and the options' shape, and the content hash of every
file in its include closure are unchanged, so touching one shared header re-flattens exactly the
stages whose closure contains it. Diagnostics produced while computing a cached value are stored
with it and replayed on a hit, so a warm build reports exactly what a cold one does; the facts the
plan reads from a stage (``FlatSource.facts``) travel with it. With a :class:`~..core.store.Store`
the entries also persist: :meth:`BuildCache.flush` writes the new ones at the end of a build, and
the next process finds them by the digest of their key, the tool's fingerprint and the resource
ceilings in effect (:func:`enigma_pack.core.limits.fingerprint`: a build that failed under a lowered
ceiling is never served under another).

**Whole builds** (:class:`BuildStore`, used by :func:`enigma_pack.build.build_pack`). The key is
the digest of every file of the pack (path, bytes; links that leave the root by their target), the
selection and the tool's fingerprint; the entry holds the manifest text, the flattened programs,
which pack files were copied where, and every diagnostic. An unchanged pack is then rebuilt by
writing those files, without loading the resolver at all. A stat index (size, mtime, inode, ctime
per file) spares re-reading unchanged files to hash them.

Entries are pickles of the compiler's own records (``Store.put_object``), stored checksummed (a
damaged entry reads as a miss); the cache folder is the user's, trusted as Python trusts its
``__pycache__``. Pack content never becomes code: it only ever appears as data inside those records.
"""

from __future__ import annotations

import hashlib
import os
import zipfile
from dataclasses import dataclass, field
from typing import Any, Callable

from .._paths import tool_fingerprint
from ..core.diagnostics import Diagnostic, Diagnostics
from ..core.limits import fingerprint as limits_fingerprint
from ..core.store import Store, cache_disabled, digest
from ..pack import PackPathError

#: Bumped when what an entry holds changes shape (the tool fingerprint covers code changes).
CACHE_VERSION = "2"


@dataclass
class CacheStats:
    """Of flattened stages (keys starting ``"flatten"``; other memoised values are not counted):
    ``hits``: reused (from memory or disk); ``loaded``: of those, read from disk; ``misses``:
    computed, i.e. stages preprocessed."""

    hits: int = 0
    misses: int = 0
    loaded: int = 0

    def reset(self) -> None:
        self.hits = self.misses = self.loaded = 0


@dataclass
class BuildCache:
    files: dict[str, tuple[tuple, str]] = field(default_factory=dict)
    values: dict[tuple, tuple[Any, list[Diagnostic]]] = field(default_factory=dict)
    stats: CacheStats = field(default_factory=CacheStats)
    engine_source: Any = None  # the engine pack's source (a DirSource), opened once per cache
    #: Where entries persist across processes (None: memory only).
    store: Store | None = None
    #: The keys of the values computed (not reused) since the cache was made, in order.
    computed: list[tuple] = field(default_factory=list, repr=False)
    #: Values computed ahead of use by worker processes (``parallel.prefetch``): key -> (value,
    #: diagnostics). :meth:`memo` takes them as computed when first asked.
    prefetched: dict[tuple, tuple] = field(default_factory=dict, repr=False)
    #: The prefetch in flight (a ``parallel.Prefetch``), or None.
    pending: Any = field(default=None, repr=False)
    #: Disk key -> memory key of entries to write at :meth:`flush` (new, or grown facts).
    _dirty: dict[str, tuple] = field(default_factory=dict, repr=False)
    #: Disk key -> (memory key, how many facts the stored entry holds).
    _facts_seen: dict[str, tuple[tuple, int]] = field(default_factory=dict, repr=False)
    #: The include-subtree memo's entries, kept across the builds of this cache (``watch``).
    subtrees: dict = field(default_factory=dict, repr=False)
    #: A cache that serves rebuilds (``watch``): a rebuild that flattens few of the stages does it
    #: in this process, where the subtree memo's entries stay for the next one (``parallel.py``).
    incremental: bool = False
    #: (resource ceilings, memory key) -> disk key.
    _disk_keys: dict[tuple, str] = field(default_factory=dict, repr=False)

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
        """``compute(diags)``'s value for ``key`` (a tuple of plain values with a stable ``repr``),
        reused from memory or the store when present, its diagnostics replayed into ``diags``."""
        counted = key[0] == "flatten"
        hit = self.values.get(key)
        if hit is None and self.store is not None:
            hit = self._load(key)
        if hit is not None:
            self.stats.hits += counted
            diags.extend(hit[1])
            return hit[0]
        self.stats.misses += counted
        self.computed.append(key)
        if self.pending is not None and key not in self.prefetched:
            self.pending.wait_for(key)
        ahead = self.prefetched.pop(key, None)
        if ahead is not None:
            value, items = ahead
        else:
            local = Diagnostics()
            value = compute(local)
            items = list(local)
        diags.extend(items)
        self.values[key] = (value, items)
        if self.store is not None:
            self._dirty[self._disk_key(key)] = key
        return value

    def answers(self, key: tuple) -> bool:
        """Whether :meth:`memo` would reuse a value for ``key`` (loading it from disk if there)."""
        if key in self.values or key in self.prefetched:
            return True
        return self.store is not None and self._load(key) is not None

    def _disk_key(self, key: tuple) -> str:
        # Asked ~3 times per stage (answers, memo, flush); a key's repr holds its whole closure.
        limits = limits_fingerprint()
        disk = self._disk_keys.get((limits, key))
        if disk is None:
            disk = self._disk_keys[(limits, key)] = digest("stage", CACHE_VERSION, tool_fingerprint(), limits, repr(key))
        return disk

    def _load(self, key: tuple) -> tuple | None:
        disk = self._disk_key(key)
        hit = self.store.get_object(disk, tuple)
        if hit is None or len(hit) != 2 or not isinstance(hit[1], list):
            return None
        self.values[key] = hit
        self.stats.loaded += key[0] == "flatten"
        self._facts_seen[disk] = (key, len(getattr(hit[0], "facts", None) or ()))
        return hit

    def end_prefetch(self) -> None:
        """Stop the prefetch in flight, if any (its unused results are dropped)."""
        if self.pending is not None:
            self.pending.close()
            self.pending = None
        self.prefetched.clear()

    def flush(self) -> int:
        """Write new entries, and loaded ones whose facts grew, to the store; returns how many."""
        self.end_prefetch()
        if self.store is None:
            return 0
        for disk, (key, count) in self._facts_seen.items():
            entry = self.values.get(key)
            grown = entry is not None and len(getattr(entry[0], "facts", None) or ()) > count
            if disk not in self._dirty and grown:
                self._dirty[disk] = key
        written = 0
        for disk, key in self._dirty.items():
            entry = self.values.get(key)
            if entry is not None and self.store.put_object(disk, entry):
                written += 1
                self._facts_seen[disk] = (key, len(getattr(entry[0], "facts", None) or ()))
        self._dirty.clear()
        if written:
            self.store.evict()
        return written


@dataclass
class BuildEntry:
    """One whole build as stored: its diagnostics and, when it had no errors, its output.

    ``copies`` maps manifest-relative destinations to the pack files copied there (textures): the
    bytes are read from the pack again on a hit (their content is part of the key).
    """

    diagnostics: list[Diagnostic]
    manifest_text: str | None = None
    programs: dict[str, str] = field(default_factory=dict)
    copies: dict[str, str] = field(default_factory=dict)
    counts: dict[str, int] | None = None


#: The stat index's own bound (its entries are stat signatures and hashes: ~1 KiB per 10 files).
INDEX_MAX_BYTES = 64 * 1024 * 1024


class BuildStore:
    """The on-disk tiers of the build cache: whole builds, flattened stages, and the stat index."""

    def __init__(self, root=None, enabled: bool = True) -> None:
        # Whole builds are read back on every unchanged build: raw, since decompressing a large
        # pack's manifest costs more than reading it.
        self.builds = Store("build", CACHE_VERSION, root, enabled=enabled, compress=False)
        self.stages = Store("stage", CACHE_VERSION, root, enabled=enabled)
        # One small entry per pack folder ever built: bounded on its own (a CI building in a new
        # temporary folder each time would otherwise grow it without end).
        self.index = Store("statindex", CACHE_VERSION, root, enabled=enabled, max_bytes=INDEX_MAX_BYTES)
        self.enabled = enabled

    @classmethod
    def default(cls) -> BuildStore:
        """The user's cache folder; off when ``$ENIGMA_PACK_NO_CACHE`` says so."""
        return cls(enabled=not cache_disabled())

    def key(self, source, selection) -> str | None:
        """The whole-build key of ``source`` (a :class:`~enigma_pack.pack.PackSource`) and
        ``selection``; None when the pack cannot be listed (the build itself reports why)."""
        if not self.enabled:
            return None
        try:
            pack = self._pack_digest(source)
        except (OSError, ValueError, PackPathError, zipfile.BadZipFile):
            return None
        return digest("build", CACHE_VERSION, tool_fingerprint(), limits_fingerprint(), pack, selection.cache_key())

    def load(self, key: str) -> BuildEntry | None:
        return self.builds.get_object(key, BuildEntry)

    def save(self, key: str, entry: BuildEntry) -> None:
        if self.builds.put_object(key, entry):
            # A small summary (diagnostics, counts) beside it, for outputs already up to date.
            self.builds.put_object(digest("summary", key), (entry.diagnostics, entry.counts))
            self.builds.evict()

    def load_summary(self, key: str) -> tuple[list[Diagnostic], dict | None] | None:
        summary = self.builds.get_object(digest("summary", key), tuple)
        return summary if summary is not None and len(summary) == 2 else None

    # ------------------------------------------------------------------------- output folders

    @staticmethod
    def output_signature(out) -> tuple | None:
        """(path, size, mtime, inode) of every file under ``out``, sorted; None when it is no folder."""
        root = os.fspath(out)
        if not os.path.isdir(root):
            return None
        sig = []
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames.sort()
            for name in sorted(filenames):
                full = os.path.join(dirpath, name)
                try:
                    st = os.lstat(full)
                except OSError:
                    return None
                sig.append((os.path.relpath(full, root), st.st_size, st.st_mtime_ns, st.st_ino))
        return tuple(sig)

    def remember_output(self, key: str, out) -> None:
        """Note that ``out`` now holds exactly the build ``key`` (as its files stand now)."""
        sig = self.output_signature(out)
        if sig is not None:
            self.builds.put_object(digest("output", os.path.realpath(out)), (key, sig))

    def output_holds(self, key: str, out) -> bool:
        """Whether ``out`` still holds exactly the build ``key``: the same build was written there
        and no file in it has been added, removed or touched since (as ``make`` judges a target)."""
        noted = self.builds.get_object(digest("output", os.path.realpath(out)), tuple)
        return (noted is not None and len(noted) == 2 and noted[0] == key
                and noted[1] == self.output_signature(out))

    # ----------------------------------------------------------------------------- pack digest

    def _pack_digest(self, source) -> str:
        files = source.files()  # first: listing the folder is what records the links that leave it
        parts: list[str] = [type(source).__name__, str(getattr(source, "name", ""))]
        parts += [f"escape:{v}->{t}" for v, t in sorted(set(getattr(source, "escapes", []) or []))]
        # Names left out for not being UTF-8 change the diagnostics (EP109), not the files read.
        parts += [f"undecodable:{n}" for n in sorted(set(getattr(source, "undecodable", []) or []))]
        root = getattr(source, "root", None)
        index_key = digest("index", os.path.realpath(root)) if root is not None else None
        index: dict = (self.index.get_object(index_key, dict) if index_key is not None else None) or {}
        fresh: dict = {}
        for path in files:
            sig = None
            if root is not None:
                try:
                    st = os.stat(os.path.join(root, path))
                    sig = (st.st_size, st.st_mtime_ns, st.st_ino, st.st_ctime_ns)
                except OSError:
                    sig = None
            known = index.get(path)
            if sig is not None and known is not None and known[0] == sig:
                sha = known[1]
            else:
                try:
                    sha = hashlib.sha256(source.read_bytes(path)).hexdigest()
                except (OSError, PackPathError) as exc:  # an unreadable file is part of the key
                    sha = f"unreadable:{type(exc).__name__}:{getattr(exc, 'reason', '')}"
                    sig = None
            if sig is not None:
                fresh[path] = (sig, sha)
            parts.append(f"{path}\0{sha}")
        if index_key is not None and fresh != index:
            self.index.put_object(index_key, fresh)
            self.index.evict()
        return digest(*parts)
