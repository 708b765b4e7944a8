"""Where the data folders (`grammars/`, `packs/`) live, in a checkout and in an installed wheel."""

from __future__ import annotations

from pathlib import Path

_HERE = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """Return the folder holding ``grammars`` or ``packs``.

    In an installed wheel they are the subpackages ``enigma_pack/grammars`` and ``enigma_pack/packs``;
    in a checkout they are the top-level folders beside ``enigma_pack/``.
    """
    installed = _HERE / name
    if installed.is_dir():
        return installed
    checkout = _HERE.parent / name
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(f"enigma-pack data folder `{name}` is missing from the installation")


def grammar_path(name: str) -> Path:
    return data_dir("grammars") / f"{name}.lark"


def pack_path(name: str) -> Path:
    return data_dir("packs") / name


_FINGERPRINT: str | None = None
_SOURCE_SUFFIXES = (".py", ".lark", ".yaml", ".json", ".glsl", ".fsh", ".vsh", ".gsh", ".csh", ".properties", ".png")


def tool_fingerprint() -> str:
    """A digest of this installation's compiler: its version and the size and mtime of every source
    and data file the build reads (the package, the grammars, the engine pack).

    Cache entries are keyed by it, so an upgrade, or an edit of a checkout, never reuses what the
    old code made. Stat only (no reads): ~200 files, a few milliseconds, once per process.
    """
    global _FINGERPRINT
    if _FINGERPRINT is None:
        # reason: `enigma_pack/__init__` is this module's own package; read at call time, not import.
        from . import __version__
        # reason: this module is imported by everything at start-up; the store only when keys are made.
        from .core.store import digest, files_fingerprint

        # The package itself without its data folders (they are listed on their own, the engine
        # pack only: other shipped packs are inputs, hashed as packs when built).
        package = files_fingerprint(_HERE, suffixes=_SOURCE_SUFFIXES,
                                    skip=("__pycache__", "packs", "grammars"))
        data = files_fingerprint(data_dir("grammars"), data_dir("packs") / "engine",
                                 suffixes=_SOURCE_SUFFIXES)
        _FINGERPRINT = digest(__version__, package, data)
    return _FINGERPRINT
