"""`enigma-pack build` and `graph`: a pack turns into a manifest folder, or into its include DAG (a tree
or Graphviz DOT). Neither imports moderngl or the runtime."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .. import console
from ..build import build_pack, resolve
from .common import (
    FORMAT_OPT,
    NO_CACHE_OPT,
    PACK_ARG,
    WARNINGS_OPT,
    command,
    exit_status,
    output_format,
    report,
    selection,
    with_selection,
)

__all__ = ["build", "graph"]


@command("build")
@PACK_ARG
@click.option("-o", "--out", "out", type=click.Path(path_type=Path), required=True, help="Output folder.")
@with_selection
@FORMAT_OPT
@WARNINGS_OPT
@NO_CACHE_OPT
def build(pack: Path, out: Path, profile, defines, sub_bundle, dimension, fmt, show_warnings) -> None:
    result = build_pack(pack, out, selection(profile, defines, sub_bundle, dimension))
    report(result.diagnostics, pack, output_format(fmt), warnings=show_warnings)
    if not result.ok:
        n = len(result.errors)
        console.stderr().print(f"[diag.error]build failed[/]: {n} error{'s' if n != 1 else ''}; `{out}` left untouched")
        sys.exit(exit_status(result.errors))
    n = result.manifest.counts()
    console.stdout().print(
        f"[result.ok]built[/] {n['passes']} passes, {n['programs']} programs, "
        f"{n['targets']} targets → [result.path]{out / 'manifest.json'}[/]"
    )


@command("graph")
@PACK_ARG
@click.option("--dot", is_flag=True, help="Print Graphviz DOT instead of a tree.")
@with_selection
@FORMAT_OPT
def graph(pack: Path, dot: bool, profile, defines, sub_bundle, dimension, fmt) -> None:
    resolved, diags = resolve(pack, selection(profile, defines, sub_bundle, dimension))
    report(diags.sorted(), pack, output_format(fmt))
    if resolved is None:
        sys.exit(1)
    g = resolved.graph
    out = console.stdout()
    if dot:
        out.print(g.to_dot(), end="", markup=False, highlight=False)
    else:
        from rich.tree import Tree  # only `graph` draws a tree (~25 ms of every build's start)

        roots = sorted(n for n in g.graph.nodes if g.graph.in_degree(n) == 0)
        tree = Tree(f"{pack.name} — {len(g.graph.nodes)} files, {g.graph.number_of_edges()} includes")

        def add(node, path: str, stack: tuple[str, ...]):
            for child in sorted(g.graph.successors(path)):
                if child in stack:
                    node.add(f"{child} (cycle)")
                    continue
                add(node.add(child), child, stack + (child,))

        for r in roots:
            add(tree.add(r), r, (r,))
        out.print(tree)
    sys.exit(1 if diags.has_errors else 0)
