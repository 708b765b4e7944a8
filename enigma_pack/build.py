"""The compiler's top-level API: pack (+ selection) → manifest on disk, with diagnostics.

``build_pack`` never raises for problems in the pack: they come back as diagnostics, and the output
folder is only replaced when the build has no errors. Anything else (a bug) stays an exception.
"""

from __future__ import annotations

import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .core.diagnostics import Diagnostic, Diagnostics, Span
from .manifest.build import Manifest, build_manifest, dump
from .pack import PackPathError, PackSource, open_pack
from .resolve.resolver import Selection, resolve_pack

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
        resolved: The resolved pack (None when it could not be resolved).
        manifest: The manifest (None after errors).
        out: The output folder written (None when nothing was written).
        errors: The error diagnostics.
    """

    diagnostics: list[Diagnostic]
    resolved: ResolvedPack | None = None
    manifest: Manifest | None = None
    out: Path | None = None
    errors: list[Diagnostic] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.errors


def open_source(pack: str | os.PathLike, diags: Diagnostics) -> PackSource | None:
    """Open the pack folder or archive ``pack``; a pack that cannot be opened becomes EP101/EP104."""
    try:
        return open_pack(pack)
    except FileNotFoundError:
        diags.emit("EP101", Span(str(pack), 1, 1), f"Pack `{pack}` is not a folder or a .zip archive")
    except PackPathError as exc:
        diags.emit("EP104" if exc.reason == "too-large" else "EP101", Span(str(pack), 1, 1), f"Pack `{pack}` cannot be opened: {exc}")
    except PACK_OPEN_ERRORS as exc:
        diags.emit("EP101", Span(str(pack), 1, 1), f"Pack `{pack}` cannot be opened: {exc}")
    return None


def resolve(pack: str | os.PathLike | PackSource, selection: Selection | None = None,
            diags: Diagnostics | None = None, cache=None) -> tuple[ResolvedPack | None, Diagnostics]:
    """Parse + resolve only (no files written). Returns (ResolvedPack | None, Diagnostics)."""
    diags = diags or Diagnostics()
    source = pack if isinstance(pack, PackSource) else open_source(pack, diags)
    if source is None:
        return None, diags
    resolved = resolve_pack(source, selection or Selection(), diags, cache)
    return resolved, diags


def build_pack(pack, out: str | os.PathLike | None, selection: Selection | None = None,
               diags: Diagnostics | None = None, cache=None) -> BuildResult:
    """Build ``pack`` (a folder, a .zip or an open :class:`PackSource`) into ``out`` (None: build in
    memory only)."""
    diags = diags or Diagnostics()
    source = pack if isinstance(pack, PackSource) else open_source(pack, diags)
    if source is None:
        return BuildResult(diags.sorted(), errors=diags.errors)
    resolved, diags = resolve(source, selection, diags, cache)
    result = BuildResult(diags.sorted(), resolved=resolved, errors=diags.errors)
    if resolved is None or diags.has_errors:
        return result
    manifest = build_manifest(resolved, source.read_bytes)
    result.manifest = manifest
    if out is not None:
        dump(manifest, out)
        result.out = Path(out)
    return result
