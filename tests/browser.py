"""Headless Chromium for the tests that look at a page as a person would: a screenshot of a URL,
read back as pixels (Debian's `chromium` package; `.ci/run` installs it)."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

__all__ = ["chromium", "screenshot"]


def chromium() -> str:
    """The browser's path; skips the test without one (fails where ENIGMA_REQUIRE_BROWSER is set)."""
    path = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
    if path is None:
        _missing("no chromium (apt-get install chromium)")
    return path


def _missing(reason: str):
    if os.environ.get("ENIGMA_REQUIRE_BROWSER"):
        pytest.fail(f"ENIGMA_REQUIRE_BROWSER is set, but {reason}")
    pytest.skip(reason)


def screenshot(url: str, out: Path, size: tuple[int, int] = (1200, 900), wait_ms: int = 0) -> np.ndarray:
    """``(H, W, 3)`` uint8 pixels of ``url`` rendered by headless Chromium at ``size``."""
    args = [chromium(), "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
            f"--window-size={size[0]},{size[1]}", f"--screenshot={out}", "--no-first-run",
            f"--user-data-dir={out.parent / 'chromium-profile'}"]
    if wait_ms:
        args.append(f"--virtual-time-budget={wait_ms}")
    proc = subprocess.run([*args, url], capture_output=True, text=True, timeout=90, check=False)
    if not out.is_file():
        # A chromium that does not start here (a snap stub, no sandbox support): like none at all.
        _missing(f"chromium wrote no screenshot: {proc.stderr[-500:]}")
    return np.asarray(Image.open(out).convert("RGB"))
