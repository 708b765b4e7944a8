"""`enigma-pack lint`: a pack turns into every diagnostic it has (properties, includes, directives,
fallbacks, pack rules, GLSL compile + link errors from the real driver) and a summary line. With
``--no-driver`` nothing loads moderngl or the runtime."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .. import console
from ..lint.portability import PORTABILITY_MODES
from ..lint.run import LintOptions, lint_pack
from .common import (
    FORMAT_OPT,
    PACK_ARG,
    command,
    exit_status,
    output_format,
    progress_bar,
    report,
    selection,
    with_selection,
)

__all__ = ["lint"]


@command("lint")
@PACK_ARG
@with_selection
@FORMAT_OPT
@click.option("--no-driver", is_flag=True, help="Skip the compile + link through the GL driver.")
@click.option("--all-profiles", is_flag=True, help="Also lint every `profile.*` of shaders.properties.")
@click.option(
    "--options", "options_mode", type=click.Choice(["default", "pairwise", "exhaustive"]), default="default",
    help="Boolean option combinations to lint (pairwise when exhaustive is too many).",
)
@click.option("--max-errors", type=click.IntRange(min=1), default=None, help="Print at most N errors.")
@click.option("--no-cache", is_flag=True, help="Ignore the caches: compile every program and preprocess every stage again.")
@click.option("--cache-dir", type=click.Path(file_okay=False, path_type=Path), default=None, help="Driver result cache folder.")
@click.option("--keep-unused", is_flag=True, help="Compile unused functions too (Iris removes them before compiling).")
@click.option("--portability", type=click.Choice(PORTABILITY_MODES), default="warn", show_default=True,
              help="What NVIDIA-only GLSL (EP316–EP319: runs in Iris on NVIDIA, rejected by Mesa and AMD) costs.")
def lint(pack: Path, profile, defines, sub_bundle, dimension, fmt, no_driver, all_profiles, options_mode,
         max_errors, no_cache, cache_dir, keep_unused, portability) -> None:
    opts = LintOptions(
        selection=selection(profile, defines, sub_bundle, dimension),
        driver=not no_driver,
        all_profiles=all_profiles,
        options=options_mode,
        cache_dir=cache_dir,
        use_cache=not no_cache,
        iris_unused=not keep_unused,
        portability=portability,
    )
    err = console.stderr()
    with progress_bar(err) as bar:
        task = bar.add_task("lint", total=None)

        def progress(what: str, i: int, n: int) -> None:
            bar.update(task, description=what[:60], completed=i, total=n)

        result = lint_pack(pack, opts, progress)
    fmt = output_format(fmt)
    report(result.diagnostics, pack, fmt, max_errors)
    if fmt in ("full", "concise"):
        n_err = len(result.errors)
        n_warn = sum(1 for d in result.diagnostics if d.severity.value == "warning")
        how = (f"{result.programs} program compiles ({result.compiled} compiled, {result.cached} cached) on "
               f"{result.driver}" if result.driver else "no driver")
        variants = f", {len(result.variants)} selections" if len(result.variants) > 1 else ""
        style = "diag.error" if n_err else ("diag.warning" if n_warn else "result.ok")
        err.print(f"[{style}]{n_err} error{'s' if n_err != 1 else ''}, {n_warn} warning{'s' if n_warn != 1 else ''}[/]"
                  f" — {how}{variants}", markup=True, highlight=False)
    sys.exit(exit_status(result.errors) if result.errors else 0)
