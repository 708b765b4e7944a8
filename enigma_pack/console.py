"""The only module that builds rich Consoles: stdout for results, stderr for diagnostics."""

from __future__ import annotations

import os
import sys

from rich.console import Console
from rich.theme import Theme

THEME = Theme(
    {
        "diag.error": "bold red",
        "diag.warning": "bold yellow",
        "diag.info": "bold cyan",
        "diag.path": "bold",
        "diag.code": "bold magenta",
        "diag.help": "green",
        "diag.note": "cyan",
        "result.ok": "bold green",
        "result.path": "underline",
    }
)


def _color() -> bool:
    # https://no-color.org: colour is off when NO_COLOR is set *and not empty*.
    return not os.environ.get("NO_COLOR")


def stdout() -> Console:
    return Console(theme=THEME, file=sys.stdout, no_color=not _color(), highlight=False, soft_wrap=True)


def stderr() -> Console:
    return Console(theme=THEME, file=sys.stderr, no_color=not _color(), highlight=False, soft_wrap=True)
