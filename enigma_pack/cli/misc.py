"""`enigma-pack explain` and `new`: a diagnostic code turns into its documentation, a name into a new
pack that lints clean and renders."""

from __future__ import annotations

import difflib
from pathlib import Path

import click
from rich.markdown import Markdown

from .. import console
from ..core.codes import registry
from ..scaffold import scaffold
from .common import command

__all__ = ["explain", "new"]


@command("explain")
@click.argument("code", required=False)
def explain(code: str | None) -> None:
    reg = registry()
    out = console.stdout()
    if code is None:
        for c in sorted(reg):
            info = reg[c]
            out.print(f"{c}  {info.severity.value:<7}  {info.name:<28}  {info.summary}", markup=False)
        return
    info = reg.get(code.upper())
    if info is None:
        near = difflib.get_close_matches(code.upper(), list(reg), n=1)
        raise click.UsageError(f"Unknown code `{code}`" + (f"; did you mean `{near[0]}`?" if near else ""))
    md = (
        f"# {info.code} {info.name} ({info.severity.value})\n\n{info.summary}\n\n"
        f"## What it does\n{info.what}\n\n## Why\n{info.why}\n\n## Example\n```\n{info.example}\n```\n\n## Fix\n{info.fix}\n"
    )
    out.print(Markdown(md))


@command("new")
@click.argument("name")
@click.option("-o", "--out", "out", type=click.Path(path_type=Path), default=None, help="Folder to create (default: ./NAME).")
@click.option("--layout", type=click.Choice(["enigma", "iris"]), default="enigma", show_default=True,
              help="enigma: an Enigma ShaderBundle on the engine library; iris: an Iris/OptiFine pack that runs "
                   "in Iris as it is (programs at shaders/, world-1/ and world1/ examples).")
def new(name: str, out: Path | None, layout: str) -> None:
    dest = out or Path(name)
    try:
        files = scaffold(dest, name, layout)
    except (ValueError, FileExistsError) as exc:
        raise click.UsageError(str(exc)) from None
    console.stdout().print(f"[result.ok]created[/] {len(files)} files in [result.path]{dest}[/] — try `enigma-pack render {dest}`")
