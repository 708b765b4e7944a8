"""Resource ceilings: how much of a pack enigma-pack reads, flattens, decodes and allocates.

A pack is untrusted input; each ceiling keeps a hostile or broken one from exhausting memory, disk
or the GPU, and each is far above what real packs use (the largest public packs read ~20 MiB and
flatten a stage to ~30,000 lines). A pack over one gets a diagnostic that names the ceiling and the
environment variable that raises it, e.g. ``ENIGMA_PACK_MAX_FILE_MB=256 enigma-pack build …``.

| ceiling | default | variable | enforced by |
|---|---:|---|---|
| one file's bytes | 64 MiB | ``ENIGMA_PACK_MAX_FILE_MB`` | every read of the pack (EP104) |
| bytes read from one pack | 1024 MiB | ``ENIGMA_PACK_MAX_PACK_MB`` | the pack reader; a zip's declared size (EP104) |
| files in one pack | 50,000 | ``ENIGMA_PACK_MAX_FILES`` | the pack listing (EP104) |
| lines of one flattened stage | 400,000 | ``ENIGMA_PACK_MAX_STAGE_LINES`` | include splicing (EP205) |
| pixels of one texture | 64 M | ``ENIGMA_PACK_MAX_TEXTURE_MPIXELS`` | texture loading (EP104 in the compiler, EP442 in the runtime) |
| GPU memory for render targets | 8192 MiB | ``ENIGMA_PACK_MAX_TARGETS_MB`` | target allocation (EP450) |

Values are read when used (a test or a long-lived process may change them); a value that is not a
positive number is ignored (the default holds).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

__all__ = ["LIMITS", "Limit", "fingerprint", "limit", "raise_hint"]


@dataclass(frozen=True, slots=True)
class Limit:
    """One ceiling: ``default`` in ``unit`` (``MiB``, ``M`` pixels or plain counts), overridable
    through the environment variable ``env``."""

    what: str
    env: str
    default: int
    unit: str = ""

    @property
    def scale(self) -> int:
        return {"MiB": 1024 * 1024, "M": 1_000_000}.get(self.unit, 1)

    def value(self) -> int:
        """The ceiling in bytes / pixels / items, the environment's value where it sets a valid one."""
        raw = os.environ.get(self.env, "").strip()
        if raw:
            try:
                number = float(raw)
            except ValueError:
                number = 0.0
            if number > 0:
                return int(number * self.scale)
        return self.default * self.scale

    def shown(self) -> str:
        """The ceiling in its own unit, as a person reads it (``64 MiB``, ``50000``)."""
        v = self.value() / self.scale
        text = f"{v:g}" if v != int(v) else str(int(v))
        return f"{text} {self.unit}".strip() if self.unit != "M" else f"{text} million pixels"


LIMITS: dict[str, Limit] = {
    "file_bytes": Limit("one file's size", "ENIGMA_PACK_MAX_FILE_MB", 64, "MiB"),
    "pack_bytes": Limit("bytes read from one pack", "ENIGMA_PACK_MAX_PACK_MB", 1024, "MiB"),
    "files": Limit("files in one pack", "ENIGMA_PACK_MAX_FILES", 50_000),
    "stage_lines": Limit("lines of one flattened stage", "ENIGMA_PACK_MAX_STAGE_LINES", 400_000),
    "texture_pixels": Limit("pixels of one texture", "ENIGMA_PACK_MAX_TEXTURE_MPIXELS", 64, "M"),
    "target_bytes": Limit("GPU memory for render targets", "ENIGMA_PACK_MAX_TARGETS_MB", 8192, "MiB"),
}


def limit(name: str) -> int:
    """The ceiling ``name`` (a key of :data:`LIMITS`) now.

        >>> limit("files") >= 1
        True
    """
    return LIMITS[name].value()


def raise_hint(name: str) -> str:
    """What a diagnostic's help says about ceiling ``name``: its value and how to raise it.

        >>> raise_hint("file_bytes")  # doctest: +ELLIPSIS
        "The ceiling on one file's size is ... MiB; raise it with `ENIGMA_PACK_MAX_FILE_MB=N` (MiB)"
    """
    lim = LIMITS[name]
    unit = {"MiB": " (MiB)", "M": " (million pixels)"}.get(lim.unit, "")
    return f"The ceiling on {lim.what} is {lim.shown()}; raise it with `{lim.env}=N`{unit}"


def fingerprint() -> str:
    """Every ceiling's value now, as text: part of the build cache's keys, so a build made under
    other ceilings (one that failed on a lowered one) is never served under these.

        >>> fingerprint().startswith("file_bytes=")
        True
    """
    return ",".join(f"{name}={lim.value()}" for name, lim in LIMITS.items())
