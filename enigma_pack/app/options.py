"""Values both the command line and the services parse: ``WxH`` sizes, ``NAME=VALUE`` option
settings, and the pack a command uses when none is named."""

from __future__ import annotations

import re
from pathlib import Path

from .._paths import pack_path

__all__ = ["MAX_SIZE", "default_pack", "parse_defines", "parse_size"]

#: Largest width or height of a render, in pixels.
MAX_SIZE = 8192


def default_pack() -> Path:
    """``packs/EnigmaDefault`` when it exists, else the engine pack."""
    flagship = pack_path("engine").parent / "EnigmaDefault"
    return flagship if flagship.is_dir() else pack_path("engine")


def parse_size(text: str) -> tuple[int, int]:
    """Parse ``WxH`` (``320x180``; ``X`` and ``*`` also separate).

    Examples:
        >>> parse_size("64x36"), parse_size(" 320 X 180 ")
        ((64, 36), (320, 180))

    Raises:
        ValueError: Not two positive whole numbers up to 8192.
    """
    m = re.fullmatch(r"\s*(\d+)\s*[xX*]\s*(\d+)\s*", text or "")
    if not m:
        raise ValueError(f"`{text}` is not WIDTHxHEIGHT (for example 320x180)")
    w, h = int(m.group(1)), int(m.group(2))
    if not (1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE):
        raise ValueError(f"`{text}`: width and height must be between 1 and {MAX_SIZE}")
    return w, h


def parse_defines(values: tuple[str, ...]) -> dict[str, str]:
    """``-D`` values (``NAME=VALUE``, or ``NAME`` for ``NAME=true``) as a mapping.

    Examples:
        >>> parse_defines(("SHADOWS", "QUALITY = 2"))
        {'SHADOWS': 'true', 'QUALITY': '2'}

    Raises:
        ValueError: A value whose name is not a macro name.
    """
    out = {}
    for v in values:
        if "=" in v:
            k, val = v.split("=", 1)
        else:
            k, val = v, "true"
        k = k.strip()
        if not k or not k.replace("_", "a").isalnum():
            raise ValueError(f"`{v}` is not NAME=VALUE")
        out[k] = val.strip()
    return out
