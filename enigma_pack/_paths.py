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
