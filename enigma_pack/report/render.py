"""Print diagnostics: ``concise`` (``path:line:col: CODE message``), ``full`` (rustc/ruff-like with a
source snippet and caret), ``json`` and ``github`` (workflow commands)."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable

from rich.console import Console
from rich.text import Text

from ..core.diagnostics import Diagnostic, Severity
from .sarif import render_sarif

PathFn = Callable[[str], str]


def _where(d: Diagnostic, display: PathFn) -> str:
    if d.span is None:
        return "<pack>"
    return f"{display(d.span.path)}:{d.span.line}:{d.span.column}"


def concise_line(d: Diagnostic, display: PathFn = str) -> str:
    return f"{_where(d, display)}: {d.code} {d.message}"


def render_concise(diags: Iterable[Diagnostic], console: Console, display: PathFn = str) -> None:
    for d in diags:
        console.print(Text(concise_line(d, display)), soft_wrap=True)


def render_full(diags: Iterable[Diagnostic], console: Console, display: PathFn = str, read_line: Callable | None = None) -> None:
    for d in diags:
        style = f"diag.{d.severity.value}"
        head = Text()
        head.append(f"{d.severity.value}[{d.code}]", style=style)
        head.append(": ")
        head.append(d.message, style="bold")
        console.print(head, soft_wrap=True)
        if d.span is not None:
            console.print(Text(f" --> {_where(d, display)}", style="diag.path"), soft_wrap=True)
            src = read_line(d.span.path, d.span.line) if read_line else None
            if src is not None:
                num = str(d.span.line)
                pad = " " * len(num)
                console.print(Text(f"{pad} |"), soft_wrap=True)
                console.print(Text(f"{num} | {src.rstrip()}"), soft_wrap=True)
                start = max(d.span.column - 1, 0)
                end = (d.span.end_column - 1) if d.span.end_column and d.span.end_line in (None, d.span.line) else start + 1
                width = max(end - start, 1)
                caret = Text(f"{pad} | " + " " * start)
                caret.append("^" * width, style=style)
                console.print(caret, soft_wrap=True)
        for n in d.notes:
            console.print(Text(f"  = note: {n}", style="diag.note"), soft_wrap=True)
        if d.help:
            console.print(Text(f"  = help: {d.help}", style="diag.help"), soft_wrap=True)
        console.print()


def render_json(diags: Iterable[Diagnostic], console: Console, display: PathFn = str) -> None:
    out = []
    for d in diags:
        j = d.to_json()
        if j["span"]:
            j["span"]["path"] = display(j["span"]["path"])
        out.append(j)
    console.print(Text(json.dumps(out, indent=2)), soft_wrap=True)


def render_github(diags: Iterable[Diagnostic], console: Console, display: PathFn = str) -> None:
    kind = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "notice"}
    for d in diags:
        msg = d.message.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
        if d.span:
            props = f"file={display(d.span.path)},line={d.span.line},col={d.span.column},title={d.code}"
        else:
            props = f"title={d.code}"
        console.print(Text(f"::{kind[d.severity]} {props}::{d.code} {msg}"), soft_wrap=True)


RENDERERS = {
    "concise": render_concise,
    "full": render_full,
    "json": render_json,
    "github": render_github,
    "sarif": render_sarif,
}
