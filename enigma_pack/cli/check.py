"""`enigma-pack check`: the CI gate (:mod:`enigma_pack.app.check`) turned into diagnostics, a table,
workflow annotations and an exit code.

Exit codes: 0 every case passed (warnings allowed), 1 a case failed or an error was reported, 2 usage
errors (click's). Nothing here imports moderngl until the command renders.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import click
from rich.table import Table
from rich.text import Text

from .. import console
from ..app.check import FAILING, CheckOptions, CheckResult, Status, github_summary, run_check, summary_line
from ..app.check.merge import merge_reports
from ..app.check.config import DEFAULT_TIMEOUT_S
from .common import NO_CACHE_OPT, command, output_format, progress_bar, report, size_option

__all__ = ["check"]


@command("check")
@click.argument("pack", type=click.Path(exists=True, path_type=Path))
@click.option("--scene", "scenes", multiple=True, metavar="NAME|FILE",
              help="Scene to check (repeatable): a built-in name or a YAML file (default: `scenes:` of "
                   "enigma-check.yaml, else `default`).")
@click.option("--profile", "profiles", multiple=True, metavar="NAME",
              help="Profile to check (repeatable; `default` is the pack's default selection).")
@click.option("--size", "size", metavar="WxH", callback=size_option, help="Render size (default: 160x90).")
@click.option("--goldens", "goldens", type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Goldens folder (default: `goldens:` of enigma-check.yaml, else PACK/goldens).")
@click.option("--update-goldens", is_flag=True, help="Record every rendered case as its golden (atomically) and pass.")
@click.option("--report", "report_dir", type=click.Path(file_okay=False, path_type=Path), default=Path("check-report"),
              show_default=True, metavar="DIR", help="Report folder (results.json, index.html, images).")
@click.option("--no-lint", is_flag=True, help="Skip the lint step.")
@click.option("--shard", "shard", metavar="K/N",
              help="Check only the K-th of N deterministic slices of the profile × scene cases (a CI matrix: one "
                   "runner per K; lint runs in shard 1); join the reports with --merge.")
@click.option("--merge", "merge", multiple=True, type=click.Path(file_okay=False, exists=True, path_type=Path),
              metavar="DIR", help="Join the report folders of `--shard` runs into one report (--report) and exit "
                                  "with their joint verdict; renders nothing (repeatable).")
@click.option("--flip", "flip", type=click.FloatRange(0.0, 1.0), metavar="MAX",
              help="Also fail a case whose mean LDR-FLIP error against its golden exceeds MAX (0..1; "
                   "overrides `tolerance.flip`). FLIP is always measured and shown.")
@click.option("--timeout", "timeout", type=click.FloatRange(min=0), metavar="SECONDS",
              help="Fail a case whose compile or any one pass takes longer than this (EP448) and go on with "
                   "the next; renders then run in a child process (default: `timeout:` of enigma-check.yaml, "
                   f"else {DEFAULT_TIMEOUT_S:g}; 0: no limit, rendered in-process).")
@click.option("--nonfinite", "nonfinite", type=click.Choice(["fail", "warn"]), default=None,
              help="What a NaN or Inf in a float target does: fail the case (the default: `nonfinite:` of "
                   "enigma-check.yaml, else fail) or warn (EP444 as a warning; the case is judged by its image).")
@click.option("--format", "fmt", type=click.Choice(["full", "concise", "json", "github"]), default=None,
              help="Output format (default: full on a terminal, concise otherwise); json prints results.json.")
@NO_CACHE_OPT
def check(pack: Path, scenes, profiles, size, goldens, update_goldens, report_dir, no_lint, shard, merge, flip,
          timeout, nonfinite, fmt) -> None:
    """Settings come from PACK/enigma-check.yaml (`scenes`, `profiles`, `size`, `goldens`, `tolerance`,
    `timeout`, `nonfinite`); options override them."""
    fmt = output_format(fmt)
    if merge:
        if shard is not None:
            raise click.UsageError("--merge joins shards; it takes no --shard")
        result = merge_reports(list(merge), report_dir, pack)
        _print(result, pack, fmt)
        sys.exit(0 if result.ok else 1)
    shard_kn = _shard(shard) if shard is not None else None
    options = CheckOptions(scenes=tuple(scenes), profiles=tuple(profiles), size=size, goldens=goldens,
                           update_goldens=update_goldens, report=report_dir, lint=not no_lint, flip=flip,
                           shard=shard_kn, timeout=timeout, nonfinite=nonfinite)
    err = console.stderr()
    with progress_bar(err) as bar:
        tasks: dict[str, object] = {}

        def progress(step: str, done: int, total: int, what: str) -> None:
            if step not in tasks:
                if step == "cases" and "lint" in tasks:
                    bar.remove_task(tasks.pop("lint"))
                tasks[step] = bar.add_task(step, total=None)
            bar.update(tasks[step], description=what[:60], completed=done, total=total)

        result = run_check(pack, options, progress)
    _print(result, pack, fmt)
    sys.exit(0 if result.ok else 1)


def _shard(text: str) -> tuple[int, int]:
    k, sep, n = text.partition("/")
    if not sep or not k.isdigit() or not n.isdigit() or not 1 <= int(k) <= int(n):
        raise click.BadParameter(f"`{text}` is not K/N with 1 <= K <= N", param_hint="--shard")
    return int(k), int(n)


def _relative(path: str) -> str:
    try:
        return os.path.relpath(path).replace(os.sep, "/")
    except ValueError:  # another drive (Windows)
        return path


def _flagged(status: Status) -> bool:
    return status in FAILING or status == Status.RENDERER_DIFFERS


def _print(result: CheckResult, pack: Path, fmt: str) -> None:
    out, err = console.stdout(), console.stderr()
    # json: stdout carries results.json alone, so diagnostics go to stderr as concise lines.
    report(result.diagnostics, pack, "concise" if fmt == "json" else fmt)
    if fmt == "json":
        out.print(Text(json.dumps(result.to_json(), indent=2)), soft_wrap=True)
    elif result.cases:
        table = Table(title=f"enigma-pack check — {result.renderer or 'no renderer'}, "
                            f"{result.size[0]}x{result.size[1]}")
        table.add_column("profile")
        table.add_column("scene")
        table.add_column("status")
        table.add_column("mean |Δ|", justify="right")
        table.add_column(f"share > {result.tolerance.pixel}", justify="right")
        table.add_column("FLIP", justify="right")
        for c in result.cases:
            style = ("diag.error" if c.status in FAILING
                     else ("diag.warning" if c.status == Status.RENDERER_DIFFERS else "result.ok"))
            table.add_row(c.profile, c.scene, Text(c.status.value, style=style),
                          "–" if c.mean is None else f"{c.mean:.2f}", "–" if c.share is None else f"{c.share:.2%}",
                          "–" if c.flip is None else f"{c.flip:.4f}")
        out.print(table)
        for c in result.cases:
            if _flagged(c.status):
                out.print(Text(f"{c.name}: {c.status} {c.code or ''} {c.message}".replace("  ", " ")), soft_wrap=True)
    if fmt == "github":
        for c in result.cases:
            if _flagged(c.status):
                kind = "error" if c.status in FAILING else "warning"
                msg = f"{c.name}: {c.status} {c.message}".replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
                # The annotation points at the golden the case is judged against (a path from the
                # workspace, where the workflow runs), on its first line.
                where = f"file={_relative(c.golden_file)},line=1," if c.golden_file else ""
                err.print(Text(f"::{kind} {where}title=enigma-pack check::{msg}"), soft_wrap=True)
        summary = os.environ.get("GITHUB_STEP_SUMMARY")
        if summary:
            try:
                with open(summary, "a", encoding="utf-8") as fh:
                    fh.write(github_summary(result))
            except OSError as exc:
                err.print(Text(f"cannot append to $GITHUB_STEP_SUMMARY `{summary}`: {exc.strerror or exc}"),
                          soft_wrap=True)
    line = summary_line(result)
    if result.report is not None:
        line += f" — report: {result.report / 'index.html'}"
    err.print(Text(line, style="result.ok" if result.ok else "diag.error"), soft_wrap=True)
