"""What every command shares: the pack argument, the selection and format options, ``WxH`` sizes,
diagnostics printed in the chosen format (with pack-relative paths and source snippets), progress
bars, and the one way a command fails (diagnostics, a ``… failed`` line, exit status 1)."""

from __future__ import annotations

import inspect
import os
import sys
from pathlib import Path
from typing import NoReturn

import click

from .. import console
from ..app.options import parse_defines, parse_size
from ..build import PACK_OPEN_ERRORS
from ..core.diagnostics import Diagnostics
from ..core.lines import split_lines
from ..pack import PackPathError, open_pack
from ..report.render import RENDERERS
from ..resolve.selection import Selection
from . import COMMANDS

__all__ = [
    "WARNINGS_OPT",
    "command",
    "FORMAT_OPT",
    "PACK_ARG",
    "defines_option",
    "fail",
    "output_format",
    "progress_bar",
    "report",
    "report_failure",
    "selection",
    "size_option",
    "with_selection",
]


def defines_option(values: tuple[str, ...]) -> dict[str, str]:
    """``-D`` values as a mapping; a malformed one is a usage error (exit 2)."""
    try:
        return parse_defines(values)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="-D") from None


def size_option(_ctx, _param, value):
    """click callback: ``--size WxH`` as ``(width, height)``."""
    if value is None:
        return None
    try:
        return parse_size(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


def _display_fn(pack: Path):
    base = pack if pack.is_dir() else None
    if base is not None and base.name == "shaders" and not (base / "shaders").is_dir():
        base = base.parent

    def display(path: str) -> str:
        if path.startswith(("engine:", "<")) or base is None:
            return path if base is not None or path.startswith(("engine:", "<")) else f"{pack.name}:{path}"
        full = base / path
        try:
            rel = os.path.relpath(full)
        except ValueError:
            return str(full)
        return rel.replace(os.sep, "/")

    return display


def _line_reader(pack: Path):
    try:
        src = open_pack(pack)
    except PACK_OPEN_ERRORS:  # no snippets from a pack that does not open (the build said why)
        return None

    cache: dict[str, list[str]] = {}

    def read_line(path: str, line: int) -> str | None:
        if path.startswith(("engine:", "<")):
            return None
        if path not in cache:
            try:
                cache[path] = split_lines(src.read_text(path))
            except (PackPathError, OSError):
                cache[path] = []
        lines = cache[path]
        return lines[line - 1] if 0 < line <= len(lines) else None

    return read_line


def report(diags, pack: Path, fmt: str, max_errors: int | None = None, warnings: bool = True) -> None:
    """Print ``diags`` of ``pack`` in format ``fmt`` (json and sarif on stdout, the others on stderr),
    keeping the first ``max_errors`` errors. With ``warnings=False`` the human formats (full,
    concise) print errors only and one line counting the rest (``build`` and ``render``; ``lint``
    shows everything)."""
    err = console.stderr()
    items = list(diags)
    quiet = 0
    if not warnings and fmt in ("full", "concise"):
        kept = [d for d in items if d.severity.value == "error"]
        quiet = sum(1 for d in items if d.severity.value == "warning")
        items = kept
    if max_errors is not None:
        errors = [d for d in items if d.severity.value == "error"]
        if len(errors) > max_errors:
            keep = set(map(id, errors[:max_errors]))
            items = [d for d in items if d.severity.value != "error" or id(d) in keep]
    display = _display_fn(pack)
    if fmt == "full":
        RENDERERS["full"](items, err, display, _line_reader(pack))
    elif fmt == "sarif":
        RENDERERS["sarif"](items, console.stdout(), display, read_line=_line_reader(pack),
                           anchor="shaders/shaders.properties")
    else:
        RENDERERS[fmt](items, err if fmt != "json" else console.stdout(), display)
    hidden = sum(1 for d in diags if d.severity.value == "error") - sum(1 for d in items if d.severity.value == "error")
    if hidden and fmt in ("full", "concise"):
        err.print(f"… and {hidden} more error{'s' if hidden != 1 else ''} (--max-errors)", markup=False)
    if quiet:
        err.print(f"{quiet} warning{'s' if quiet != 1 else ''} not shown (`--warnings` shows them; "
                  "`enigma-pack lint` lists every diagnostic)", markup=False, highlight=False)


def _no_cache(ctx, param, value: bool) -> bool:
    if value:
        # One switch for every on-disk cache of this process (builds, stages, meshes, Mesa's shader
        # cache, lint's driver results), whichever layer reads them.
        os.environ["ENIGMA_PACK_NO_CACHE"] = "1"
    return value


NO_CACHE_OPT = click.option(
    "--no-cache", is_flag=True, expose_value=False, callback=_no_cache,
    help="Ignore every on-disk cache (builds, meshes, Mesa's shaders) and write nothing to them.",
)

WARNINGS_OPT = click.option("--warnings", "show_warnings", is_flag=True,
                            help="Print warnings too (by default only errors and a count of warnings).")


def report_failure(diags: Diagnostics, pack: Path, fmt: str, what: str, verb: str = "render",
                   warnings: bool = True) -> None:
    """Print ``diags`` (sorted; ``warnings=False``: errors and a count of warnings) and
    ``VERB failed: WHAT (N errors)``."""
    report(diags.sorted(), pack, fmt, warnings=warnings)
    n = len(diags.errors)
    console.stderr().print(f"[diag.error]{verb} failed[/]: {what}" + (f" ({n} error{'s' if n != 1 else ''})" if n else ""))


#: Diagnostics about what the command line asked for (an unknown option, profile, sub-bundle or
#: dimension): when they are the only errors, the command exits 2, as for click's usage errors.
USAGE_CODES = frozenset({"EP230", "EP231", "EP266", "EP267"})


def exit_status(diags) -> int:
    """2 when every error is a :data:`USAGE_CODES` one (a usage error), else 1."""
    errors = [d for d in diags if d.severity.value == "error"]
    return 2 if errors and all(d.code in USAGE_CODES for d in errors) else 1


def fail(diags: Diagnostics, pack: Path, fmt: str, what: str, verb: str = "render", warnings: bool = True) -> NoReturn:
    """:func:`report_failure`, then exit 1 (2 for a usage error: :func:`exit_status`)."""
    report_failure(diags, pack, fmt, what, verb, warnings)
    sys.exit(exit_status(diags))


selection_options = [
    click.option("--profile", "profile", metavar="NAME", help="Quality profile (`profile.NAME` in shaders.properties)."),
    click.option("-D", "defines", multiple=True, metavar="NAME=VALUE", help="Set an option (repeatable)."),
    click.option("--sub-bundle", "sub_bundle", metavar="NAME", help="Sub-bundle overlay from `shaders/bundle/NAME/`."),
    click.option("--dimension", metavar="NAME", help="Dimension program set (overworld, nether, end, or a folder)."),
]


def with_selection(f):
    """Add ``--profile``, ``-D``, ``--sub-bundle`` and ``--dimension`` to a command."""
    for opt in reversed(selection_options):
        f = opt(f)
    return f


def selection(profile, defines, sub_bundle, dimension) -> Selection:
    return Selection(profile=profile, defines=defines_option(defines), sub_bundle=sub_bundle, dimension=dimension)


PACK_ARG = click.argument("pack", type=click.Path(exists=True, path_type=Path))
FORMAT_OPT = click.option(
    "--format", "fmt", type=click.Choice(["full", "concise", "json", "github", "sarif"]), default=None,
    help="Diagnostic format (default: full on a terminal, concise otherwise).",
)


def output_format(fmt: str | None) -> str:
    """The ``--format`` value, or its default: full on a terminal, concise otherwise."""
    if fmt:
        return fmt
    return "full" if sys.stderr.isatty() else "concise"


def progress_bar(err, *, styled: bool = True):
    """A transient progress bar on ``err`` (off when it is not a terminal)."""
    text = "[progress.description]{task.description}" if styled else "{task.description}"
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    return Progress(TextColumn(text), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                    console=err, transient=True, disable=not err.is_terminal)


def command(name: str):
    """Declare the click command ``name``: its help opens with its summary from the one command table
    (:data:`enigma_pack.cli.COMMANDS`, which ``enigma-pack --help`` lists without importing commands),
    followed by the function's docstring, if any."""

    def wrap(f):
        rest = inspect.cleandoc(f.__doc__ or "")
        return click.command(name, help=COMMANDS[name][1] + (f"\n\n{rest}" if rest else ""))(f)

    return wrap
