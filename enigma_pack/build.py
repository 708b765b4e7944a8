"""The compiler's top-level API: pack (+ selection) → manifest on disk, with diagnostics.

``build_pack`` never raises for problems in the pack: they come back as diagnostics, and the output
folder is only replaced when the build has no errors. Anything else (a bug) stays an exception.
"""

from __future__ import annotations

import os
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .core.diagnostics import Diagnostic, Diagnostics, Span
from .core.limits import raise_hint
from .manifest.build import Manifest, build_manifest, dump
from .pack import PackPathError, PackSource, open_pack
from .resolve.cache import BuildCache, BuildEntry, BuildStore
from .resolve.selection import Selection

if TYPE_CHECKING:
    from .resolve.resolver import ResolvedPack

__all__ = ["PACK_OPEN_ERRORS", "BuildResult", "build_pack", "open_source", "resolve"]

#: What opening a pack the user named can raise: unreadable files and folders (OSError), bad or
#: oversized archives (PackPathError, zipfile.BadZipFile), undecodable names (UnicodeDecodeError, a
#: ValueError).
PACK_OPEN_ERRORS = (OSError, ValueError, PackPathError, zipfile.BadZipFile)


@dataclass
class BuildResult:
    """What one build produced.

    Attributes:
        diagnostics: Every diagnostic, sorted.
        resolved: The resolved pack (None when it could not be resolved, or when the whole build
            came from the on-disk cache: ``cached``).
        manifest: The manifest (None after errors).
        out: The output folder written (None when nothing was written).
        errors: The error diagnostics.
    """

    diagnostics: list[Diagnostic]
    resolved: ResolvedPack | None = None
    manifest: Manifest | None = None
    out: Path | None = None
    errors: list[Diagnostic] = field(default_factory=list)
    cached: bool = False

    @property
    def ok(self) -> bool:
        return not self.errors


def open_source(pack: str | os.PathLike, diags: Diagnostics) -> PackSource | None:
    """Open the pack folder or archive ``pack``; a pack that cannot be opened becomes EP101/EP104."""
    try:
        source = open_pack(pack)
        source.files()  # the listing: past the file-count ceiling, the pack does not open
        return source
    except FileNotFoundError:
        diags.emit("EP101", Span(str(pack), 1, 1), f"Pack `{pack}` is not a folder or a .zip archive")
    except PackPathError as exc:
        diags.emit("EP104" if exc.reason == "too-large" else "EP101", Span(str(pack), 1, 1), f"Pack `{pack}` cannot be opened: {exc}",
                   help=raise_hint(exc.limit) if exc.limit else None)
    except PACK_OPEN_ERRORS as exc:
        diags.emit("EP101", Span(str(pack), 1, 1), f"Pack `{pack}` cannot be opened: {exc}")
    return None


def resolve(pack: str | os.PathLike | PackSource, selection: Selection | None = None,
            diags: Diagnostics | None = None, cache=None) -> tuple[ResolvedPack | None, Diagnostics]:
    """Parse + resolve only (no files written). Returns (ResolvedPack | None, Diagnostics)."""
    # reason: the resolver loads lark and networkx; a build served from the cache never needs them.
    from .resolve.resolver import resolve_pack

    diags = diags or Diagnostics()
    source = pack if isinstance(pack, PackSource) else open_source(pack, diags)
    if source is None:
        return None, diags
    resolved = resolve_pack(source, selection or Selection(), diags, cache)
    return resolved, diags


def build_pack(pack, out: str | os.PathLike | None, selection: Selection | None = None,
               diags: Diagnostics | None = None, cache=None, persist: bool = True) -> BuildResult:
    """Build ``pack`` (a folder, a .zip or an open :class:`PackSource`) into ``out`` (None: build in
    memory only).

    ``persist`` uses the on-disk build cache (``resolve/cache.py``; off with
    ``$ENIGMA_PACK_NO_CACHE``): an unchanged pack and selection restore the whole build, and
    otherwise unchanged stages are not preprocessed again. A caller's own in-memory ``cache``
    (``watch``) gets the stage tier only, since it wants the resolved pack back.
    """
    fresh = diags is None or len(diags) == 0
    diags = diags or Diagnostics()
    selection = selection or Selection()
    source = pack if isinstance(pack, PackSource) else open_source(pack, diags)
    if source is None:
        return BuildResult(diags.sorted(), errors=diags.errors)
    store = BuildStore.default() if persist else None
    key = None
    if store is not None and store.enabled:
        if cache is None and fresh:
            key = store.key(source, selection)
            if key is not None and out is not None and store.output_holds(key, out):
                summary = store.load_summary(key)
                if summary is not None:
                    return _up_to_date(summary, Path(out), diags)
            entry = store.load(key) if key is not None else None
            restored = _restore(entry, source, out, diags) if entry is not None else None
            if restored is not None:
                if restored.out is not None:
                    store.remember_output(key, restored.out)
                return restored
            cache = BuildCache()
        if cache is not None and cache.store is None:
            cache.store = store.stages
    resolved, diags = resolve(source, selection, diags, cache)
    if cache is not None:
        cache.flush()
    result = BuildResult(diags.sorted(), resolved=resolved, errors=diags.errors)
    if resolved is None or diags.has_errors:
        if key is not None and store.key(source, selection) == key:
            store.save(key, BuildEntry(result.diagnostics))
        return result
    manifest = build_manifest(resolved, source.read_bytes)
    manifest.text = manifest.to_json_text()
    result.manifest = manifest
    if out is not None:
        dump(manifest, out)
        result.out = Path(out)
    # Saved only when the pack did not change while it was being built (the key is read again:
    # stat only), so an entry never holds a build of other content than its key says.
    if key is not None and store.key(source, selection) == key:
        store.save(key, BuildEntry(result.diagnostics, manifest.text, dict(manifest.programs),
                                   dict(sorted(resolved.texture_files.items())), manifest.counts()))
        if result.out is not None:
            store.remember_output(key, result.out)
    return result


class _ProgramsOnDisk(Mapping):
    """The flattened program texts of an output folder, read when asked for."""

    def __init__(self, out: Path) -> None:
        self._out = out
        self._names: list[str] | None = None

    def _list(self) -> list[str]:
        if self._names is None:
            folder = self._out / "programs"
            self._names = sorted(f"programs/{p.name}" for p in folder.iterdir()) if folder.is_dir() else []
        return self._names

    def __getitem__(self, rel: str) -> str:
        if rel not in self._list():
            raise KeyError(rel)
        return (self._out / rel).read_text(encoding="utf-8")

    def __iter__(self):
        return iter(self._list())

    def __len__(self) -> int:
        return len(self._list())


def _up_to_date(summary: tuple, out: Path, diags: Diagnostics) -> BuildResult:
    """The build ``out`` already holds: its diagnostics replayed, nothing written."""
    diagnostics, counts = summary
    diags.extend(diagnostics)
    result = BuildResult(diags.sorted(), errors=diags.errors, cached=True)
    if not result.errors:
        result.manifest = Manifest(None, _ProgramsOnDisk(out), {}, counts=counts,
                                   text_file=out / "manifest.json")
        result.out = out
    return result


def _restore(entry: BuildEntry, source: PackSource, out, diags: Diagnostics) -> BuildResult | None:
    """A build from its stored entry: diagnostics replayed, output written as a build writes it.
    None when a copied file can no longer be read (it changed under us): then the pack is built."""
    try:
        files = {dest: source.read_bytes(src) for dest, src in entry.copies.items()}
    except (OSError, PackPathError):
        return None
    diags.extend(entry.diagnostics)
    result = BuildResult(diags.sorted(), errors=diags.errors, cached=True)
    if entry.manifest_text is None:
        return result
    manifest = Manifest(None, dict(entry.programs), files, text=entry.manifest_text, counts=entry.counts)
    result.manifest = manifest
    if out is not None:
        dump(manifest, out)
        result.out = Path(out)
    return result
