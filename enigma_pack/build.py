"""The compiler's top-level API: pack (+ selection) → manifest on disk, with diagnostics.

``build_pack`` never raises for problems in the pack: they come back as diagnostics, and the output
folder is only replaced when the build has no errors.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from .core.diagnostics import Diagnostic, Diagnostics, Span
from .pack import PackPathError, PackSource, open_pack


@dataclass
class BuildResult:
    diagnostics: list[Diagnostic]
    resolved: object | None = None
    manifest: object | None = None
    out: Path | None = None
    errors: list[Diagnostic] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.errors


def open_source(pack: str | os.PathLike, diags: Diagnostics) -> PackSource | None:
    try:
        return open_pack(pack)
    except FileNotFoundError:
        diags.emit("EP101", Span(str(pack), 1, 1), f"Pack `{pack}` is not a folder or a .zip archive")
    except PackPathError as exc:
        diags.emit("EP104" if exc.reason == "too-large" else "EP101", Span(str(pack), 1, 1), f"Pack `{pack}` cannot be opened: {exc}")
    except (OSError, ValueError) as exc:  # zipfile.BadZipFile is a ValueError subclass? no: Exception
        diags.emit("EP101", Span(str(pack), 1, 1), f"Pack `{pack}` cannot be opened: {exc}")
    except Exception as exc:  # corrupt archives raise zipfile.BadZipFile (an Exception)
        diags.emit("EP101", Span(str(pack), 1, 1), f"Pack `{pack}` cannot be opened: {exc}")
    return None


def resolve(pack: str | os.PathLike | PackSource, selection=None, diags: Diagnostics | None = None, cache=None):
    """Parse + resolve only (no files written). Returns (ResolvedPack | None, Diagnostics)."""
    from .resolve.resolver import Selection, resolve_pack

    diags = diags or Diagnostics()
    source = pack if isinstance(pack, PackSource) else open_source(pack, diags)
    if source is None:
        return None, diags
    resolved = resolve_pack(source, selection or Selection(), diags, cache)
    return resolved, diags


def build_pack(pack, out: str | os.PathLike | None, selection=None, diags: Diagnostics | None = None, cache=None) -> BuildResult:
    from .manifest.build import build_manifest, dump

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
