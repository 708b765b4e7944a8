"""Open a pack (folder or .zip) as a confined, read-only tree of pack-relative POSIX paths.

Every read in the compiler goes through :class:`PackSource`. Paths are virtual (``shaders/lib/x.glsl``),
normalised without ever climbing above the pack root; a symlink or zip entry that would leave the root
is refused. Sizes are bounded so a hostile pack cannot exhaust memory.
"""

from __future__ import annotations

import errno
import os
import posixpath
import stat
import zipfile
from dataclasses import dataclass
from pathlib import Path

from .core.limits import limit

# Sizes are bounded (enigma_pack.core.limits, each raisable through the environment): one file's
# bytes (`file_bytes`), the bytes read from one pack and a zip's declared total (`pack_bytes`), the
# files in one pack (`files`).
#: Name endings of pack files: a folder named so is reported (a program or properties file that is a
#: folder), not taken for a program.
PACK_FILE_SUFFIXES = (".fsh", ".vsh", ".gsh", ".csh", ".tcs", ".tes", ".glsl", ".properties", ".json", ".yaml")


def file_kind(full: str | os.PathLike) -> str | None:
    """What is at ``full`` when it is not a regular file ("a folder", "a FIFO", "a device", "a socket",
    "a symlink loop", "a broken symlink"); None for a regular file or nothing at all. Never opens it.

    Examples:
        >>> file_kind("/dev/null"), file_kind("/"), file_kind("/nonexistent/x")
        ('a device', 'a folder', None)
    """
    try:
        mode = os.stat(full).st_mode
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            return "a symlink loop"
        if os.path.islink(full):
            return "a broken symlink"
        return None
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


class PackPathError(Exception):
    """A path that is malformed or leaves the pack root. ``reason`` is one of
    ``parent``, ``absolute``, ``symlink``, ``missing``, ``too-large``, ``not-a-file``; a
    ``too-large`` one names the ceiling (``limit``, a key of :data:`enigma_pack.core.limits.LIMITS`)."""

    def __init__(self, path: str, reason: str, detail: str = "", limit: str | None = None) -> None:
        super().__init__(f"{path}: {reason} {detail}".strip())
        self.path = path
        self.reason = reason
        self.detail = detail
        self.limit = limit


def _count_read(source, path: str, data: bytes) -> bytes:
    """Add ``data`` to the bytes read from ``source``; past the pack ceiling, refuse it."""
    if not getattr(source, "limited", True):
        return data
    total = getattr(source, "bytes_read", 0) + len(data)
    object.__setattr__(source, "bytes_read", total)
    if total > limit("pack_bytes"):
        raise PackPathError(path, "too-large", f"(the pack: more than {limit('pack_bytes')} bytes read)",
                            limit="pack_bytes")
    return data


def normalize(path: str, base: str = "") -> str:
    """Join ``path`` onto the virtual folder ``base`` and normalise, refusing escapes.

    Examples:
        >>> normalize("../lib/x.glsl", "shaders/program")
        'shaders/lib/x.glsl'
        >>> normalize("a/./b//c.glsl")
        'a/b/c.glsl'
    """
    if "\x00" in path:
        raise PackPathError(path, "malformed", "(NUL character)")
    p = path.replace("\\", "/")
    if p.startswith("/") or (len(p) > 1 and p[1] == ":" and p[0].isalpha()):
        raise PackPathError(path, "absolute")
    joined = posixpath.join(base, p) if base else p
    parts: list[str] = []
    for seg in joined.split("/"):
        if seg in ("", "."):
            continue
        if seg == "..":
            if not parts:
                raise PackPathError(path, "parent")
            parts.pop()
            continue
        parts.append(seg)
    return "/".join(parts)


@dataclass(frozen=True)
class PackFile:
    path: str
    size: int


class PackSource:
    """A read-only view of a pack. Subclasses: :class:`DirSource`, :class:`ZipSource`."""

    #: Display name (the folder or archive name the user gave).
    name: str

    def files(self) -> list[str]:
        raise NotImplementedError

    def read_bytes(self, path: str) -> bytes:
        raise NotImplementedError

    def is_file(self, path: str) -> bool:
        return path in self._file_set()

    def is_dir(self, path: str) -> bool:
        prefix = path.rstrip("/") + "/"
        return any(f.startswith(prefix) for f in self.files())

    def listdir(self, path: str) -> list[str]:
        """Direct children (names) of a virtual folder, sorted."""
        prefix = path.rstrip("/") + "/" if path else ""
        names = set()
        for f in self.files():
            if f.startswith(prefix):
                names.add(f[len(prefix):].split("/", 1)[0])
        return sorted(names)

    def escapes_root(self, path: str) -> bool:
        """True when ``path`` names an entry (a symlink, an archive entry) that points outside the root."""
        return any(v == path for v, _ in getattr(self, "escapes", []))

    def kind(self, path: str) -> str | None:
        """What ``path`` is when it exists but is not a regular file (:func:`file_kind`), else None."""
        return None

    def read_text(self, path: str, encoding: str = "utf-8") -> str:
        data = self.read_bytes(path)
        if encoding == "utf-8":
            text = data.decode("utf-8", errors="replace")
            if text.startswith("\ufeff"):
                text = text[1:]
            return text
        return data.decode(encoding, errors="replace")

    def case_insensitive_match(self, path: str) -> str | None:
        low = path.lower()
        for f in self.files():
            if f.lower() == low and f != path:
                return f
        return None

    def _file_set(self) -> frozenset[str]:
        cached = getattr(self, "_fs_cache", None)
        if cached is None:
            cached = frozenset(self.files())
            object.__setattr__(self, "_fs_cache", cached)
        return cached


def _undecodable(name: str) -> bool:
    """A file name that was not valid UTF-8 on disk (os.walk hands such bytes back as surrogates)."""
    try:
        name.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


def _escaped(name: str) -> str:
    """``name`` with its undecodable bytes written as ``\\xNN`` (printable, and the same every time)."""
    return name.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


class DirSource(PackSource):
    """A pack folder. ``limited=False`` (the engine pack shipped with enigma-pack, trusted) reads
    without the ceilings of :mod:`enigma_pack.core.limits`."""

    def __init__(self, root: Path, limited: bool = True) -> None:
        self.root = Path(root)
        self.limited = limited
        self._listing_error: PackPathError | None = None
        self.real_root = Path(os.path.realpath(self.root))
        self.name = self.root.name
        self._files: list[str] | None = None
        self.escapes: list[tuple[str, str]] = []  # (virtual path, target) of symlinks pointing out
        self.undecodable: list[str] = []  # names that are not valid UTF-8, escaped (left out)
        # (virtual path, what it is) of entries that are no regular files (a FIFO, a device, a link
        # loop, a folder named like a pack file): left out, each said once.
        self.special: list[tuple[str, str]] = []
        self._real_dirs: dict[str, str] = {}  # pack folder -> its real path (resolved once)

    def _inside(self, real: str) -> bool:
        root = str(self.real_root)
        return real == root or real.startswith(root + os.sep)

    def files(self) -> list[str]:
        """Every regular file of the pack (pack-relative, sorted). Raises :class:`PackPathError`
        (``too-large``) past the file-count ceiling, and again on every later call."""
        if self._listing_error is not None:
            raise self._listing_error
        if self._files is None:
            out: list[str] = []
            for dirpath, dirnames, filenames in os.walk(self.root, followlinks=False):
                rel_dir = os.path.relpath(dirpath, self.root)
                rel_dir = "" if rel_dir == "." else rel_dir.replace(os.sep, "/")
                keep = []
                for d in sorted(dirnames):
                    full = os.path.join(dirpath, d)
                    if os.path.islink(full):
                        real = os.path.realpath(full)
                        vpath = f"{rel_dir}/{d}" if rel_dir else d
                        if not self._inside(real):
                            self.escapes.append((vpath, real))
                        # Linked folders are not walked (a link cycle could never end); their files
                        # are still readable by explicit path when the link stays inside the root.
                        continue
                    keep.append(d)
                dirnames[:] = []
                for d in keep:
                    if _undecodable(d):
                        self.undecodable.append(_escaped(f"{rel_dir}/{d}/" if rel_dir else f"{d}/"))
                    else:
                        if d.lower().endswith(PACK_FILE_SUFFIXES):
                            self.special.append((f"{rel_dir}/{d}" if rel_dir else d, "a folder"))
                        dirnames.append(d)
                for f in sorted(filenames):
                    full = os.path.join(dirpath, f)
                    vpath = f"{rel_dir}/{f}" if rel_dir else f
                    if _undecodable(f):
                        # No pack text can name it, and no manifest can hold it: left out, said once.
                        self.undecodable.append(_escaped(vpath))
                        continue
                    if os.path.islink(full):
                        real = os.path.realpath(full)
                        if not self._inside(real):
                            self.escapes.append((vpath, real))
                            continue
                    kind = file_kind(full)
                    if kind is not None:
                        self.special.append((vpath, kind))
                        continue
                    if not os.path.exists(full):
                        continue  # gone since the folder was listed
                    out.append(vpath)
                    if self.limited and len(out) > limit("files"):
                        self._listing_error = PackPathError(self.name, "too-large",
                                                            f"(more than {limit('files')} files)", limit="files")
                        raise self._listing_error
            self._files = sorted(out)
        return self._files

    def is_file(self, path: str) -> bool:
        try:
            full = self._checked(path)
        except PackPathError:
            return False
        return full.is_file()

    def escapes_root(self, path: str) -> bool:
        try:
            self._checked(path)
        except PackPathError as exc:
            return exc.reason == "symlink"
        return False

    def kind(self, path: str) -> str | None:
        try:
            full = self._checked(path)
        except PackPathError:
            return None
        return file_kind(full)

    def _checked(self, path: str) -> Path:
        vpath = normalize(path)
        full = self.root / vpath
        # realpath of the folder once per folder; the file itself is resolved only when it is a
        # link (a large pack reads thousands of files from a few dozen folders).
        folder, _, leaf = vpath.rpartition("/")
        real_dir = self._real_dirs.get(folder)
        if real_dir is None:
            real_dir = self._real_dirs[folder] = os.path.realpath(self.root / folder)
        if not leaf or os.path.islink(full):
            real = os.path.realpath(full)
        else:
            real = os.path.join(real_dir, leaf)
        if not self._inside(real):
            raise PackPathError(path, "symlink", f"(resolves to {real})")
        return full

    def read_bytes(self, path: str) -> bytes:
        """The bytes of a regular file of the pack. Opened without blocking (a FIFO swapped in after
        the listing cannot hang the read) and checked on the open file (no gap between the check
        and the read), then read no further than the size limit (a file that grows is cut off)."""
        full = self._checked(path)
        try:
            fd = os.open(full, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        except FileNotFoundError:
            raise PackPathError(path, "missing", f"({file_kind(full)})" if os.path.islink(full) else "") from None
        except OSError as exc:
            what = "a symlink loop" if exc.errno == errno.ELOOP else file_kind(full)
            if what is not None:  # a socket (ENXIO), a loop: something that is no file
                raise PackPathError(path, "not-a-file", f"({what})") from None
            raise
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            os.close(fd)
            raise PackPathError(path, "not-a-file", f"({file_kind(full) or 'not a regular file'})")
        with os.fdopen(fd, "rb") as fh:
            most = limit("file_bytes") if self.limited else st.st_size
            if st.st_size > most:
                raise PackPathError(path, "too-large", f"({st.st_size} bytes)", limit="file_bytes")
            data = fh.read(most + 1)
        if len(data) > most:
            raise PackPathError(path, "too-large", f"(more than {most} bytes)", limit="file_bytes")
        return _count_read(self, path, data)


class ZipSource(PackSource):
    def __init__(self, archive: Path, prefix: str = "") -> None:
        self.archive = Path(archive)
        self.name = self.archive.name
        self._zip = zipfile.ZipFile(self.archive)
        self.escapes: list[tuple[str, str]] = []
        entries: dict[str, zipfile.ZipInfo] = {}
        total = 0
        for info in self._zip.infolist():
            if info.is_dir():
                continue
            # Symlinks stored in a zip (unix mode S_IFLNK) are never followed.
            mode = (info.external_attr >> 16) & 0xFFFF
            try:
                vpath = normalize(info.filename)
            except PackPathError:
                self.escapes.append((info.filename, "archive entry outside the root"))
                continue
            if stat.S_ISLNK(mode):
                self.escapes.append((vpath, "symlink entry in archive"))
                continue
            total += info.file_size
            if total > limit("pack_bytes"):
                raise PackPathError(self.name, "too-large", f"(the archive declares more than {limit('pack_bytes')} "
                                                            "bytes)", limit="pack_bytes")
            if len(entries) > limit("files"):
                raise PackPathError(self.name, "too-large", f"(more than {limit('files')} files)", limit="files")
            entries[vpath] = info
        self._prefix = prefix
        self._entries = {k[len(prefix):]: v for k, v in entries.items() if k.startswith(prefix)}

    def files(self) -> list[str]:
        return sorted(self._entries)

    def read_bytes(self, path: str) -> bytes:
        vpath = normalize(path)
        info = self._entries.get(vpath)
        if info is None:
            raise PackPathError(path, "missing")
        most = limit("file_bytes")
        if info.file_size > most:
            raise PackPathError(path, "too-large", f"({info.file_size} bytes)", limit="file_bytes")
        with self._zip.open(info) as fh:
            data = fh.read(most + 1)
        if len(data) > most:
            raise PackPathError(path, "too-large", f"(more than {most} bytes)", limit="file_bytes")
        return _count_read(self, path, data)


def open_pack(path: str | os.PathLike) -> PackSource:
    """Open a pack folder or .zip. The returned source is rooted at the folder that holds ``shaders/``
    (a zip holding one top folder with ``shaders/`` inside is rooted at that folder)."""
    p = Path(path)
    if p.is_dir():
        if p.name == "shaders" and not (p / "shaders").is_dir():
            # The user pointed at the shaders folder itself: root at its parent, so paths read shaders/…
            return _SubSource(DirSource(p.parent), "shaders")
        return DirSource(p)
    if p.is_file() and zipfile.is_zipfile(p):
        z = ZipSource(p)
        names = z.files()
        if not any(n.startswith("shaders/") for n in names):
            tops = {n.split("/", 1)[0] for n in names if "/" in n}
            for top in sorted(tops):
                if any(n.startswith(f"{top}/shaders/") for n in names):
                    return ZipSource(p, prefix=f"{top}/")
        return z
    raise FileNotFoundError(str(p))


class _SubSource(PackSource):
    """Only the ``shaders/`` subtree of a folder is visible (the pack root is confinement root)."""

    def __init__(self, inner: DirSource, sub: str) -> None:
        self.inner = inner
        self.sub = sub
        self.name = inner.name
        self.root = inner.root
        self.escapes = inner.escapes

    def files(self) -> list[str]:
        return [f for f in self.inner.files() if f.startswith(self.sub + "/")]

    def read_bytes(self, path: str) -> bytes:
        vpath = normalize(path)
        if not vpath.startswith(self.sub + "/"):
            raise PackPathError(path, "parent")
        return self.inner.read_bytes(vpath)

    def is_file(self, path: str) -> bool:
        try:
            vpath = normalize(path)
        except PackPathError:
            return False
        return vpath.startswith(self.sub + "/") and self.inner.is_file(vpath)

    def escapes_root(self, path: str) -> bool:
        return self.inner.escapes_root(path)
