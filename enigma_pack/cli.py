"""The ``enigma-pack`` command line (click + rich).

Exit codes: 0 success (warnings allowed), 1 the pack has errors, 2 usage errors (click's own).
``build`` and ``graph`` never import moderngl.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import click

from . import __version__


def _parse_defines(values: tuple[str, ...]) -> dict[str, str]:
    out = {}
    for v in values:
        if "=" in v:
            k, val = v.split("=", 1)
        else:
            k, val = v, "true"
        k = k.strip()
        if not k or not k.replace("_", "a").isalnum():
            raise click.BadParameter(f"`{v}` is not NAME=VALUE", param_hint="-D")
        out[k] = val.strip()
    return out


def _display_fn(pack: Path):
    base = pack if pack.is_dir() else None
    if base is not None and base.name == "shaders" and not (base / "shaders").is_dir():
        base = base.parent

    def display(path: str) -> str:
        if path.startswith("engine:") or path.startswith("<") or base is None:
            return path if base is not None or path.startswith(("engine:", "<")) else f"{pack.name}:{path}"
        full = base / path
        try:
            rel = os.path.relpath(full)
        except ValueError:
            return str(full)
        return rel.replace(os.sep, "/")

    return display


def _line_reader(pack: Path):
    from .pack import PackPathError, open_pack

    try:
        src = open_pack(pack)
    except Exception:  # noqa: BLE001 - snippets are best-effort
        return None

    cache: dict[str, list[str]] = {}

    def read_line(path: str, line: int) -> str | None:
        if path.startswith(("engine:", "<")):
            return None
        if path not in cache:
            try:
                cache[path] = src.read_text(path).splitlines()
            except (PackPathError, OSError):
                cache[path] = []
        lines = cache[path]
        return lines[line - 1] if 0 < line <= len(lines) else None

    return read_line


def report(diags, pack: Path, fmt: str, max_errors: int | None = None) -> None:
    from . import console
    from .report.render import RENDERERS

    err = console.stderr()
    items = list(diags)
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
    hidden = len(list(diags)) - len(items)
    if hidden and fmt in ("full", "concise"):
        err.print(f"… and {hidden} more error{'s' if hidden != 1 else ''} (--max-errors)", markup=False)


selection_options = [
    click.option("--profile", "profile", metavar="NAME", help="Quality profile (`profile.NAME` in shaders.properties)."),
    click.option("-D", "defines", multiple=True, metavar="NAME=VALUE", help="Set an option (repeatable)."),
    click.option("--sub-bundle", "sub_bundle", metavar="NAME", help="Sub-bundle overlay from `shaders/bundle/NAME/`."),
    click.option("--dimension", metavar="NAME", help="Dimension program set (overworld, nether, end, or a folder)."),
]


def with_selection(f):
    for opt in reversed(selection_options):
        f = opt(f)
    return f


def _selection(profile, defines, sub_bundle, dimension):
    from .resolve.resolver import Selection

    return Selection(profile=profile, defines=_parse_defines(defines), sub_bundle=sub_bundle, dimension=dimension)


PACK_ARG = click.argument("pack", type=click.Path(exists=True, path_type=Path))
FORMAT_OPT = click.option(
    "--format", "fmt", type=click.Choice(["full", "concise", "json", "github", "sarif"]), default=None,
    help="Diagnostic format (default: full on a terminal, concise otherwise).",
)


def _fmt(fmt: str | None) -> str:
    if fmt:
        return fmt
    return "full" if sys.stderr.isatty() else "concise"


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="enigma-pack")
def main() -> None:
    """enigma-pack: build, lint and render shader packs (Enigma ShaderBundles and Iris/OptiFine packs)."""


@main.command()
@PACK_ARG
@click.option("-o", "--out", "out", type=click.Path(path_type=Path), required=True, help="Output folder.")
@with_selection
@FORMAT_OPT
def build(pack: Path, out: Path, profile, defines, sub_bundle, dimension, fmt) -> None:
    """Compile PACK into OUT/manifest.json plus flattened programs in OUT/programs/."""
    from . import console
    from .build import build_pack

    sel = _selection(profile, defines, sub_bundle, dimension)
    result = build_pack(pack, out, sel)
    report(result.diagnostics, pack, _fmt(fmt))
    if not result.ok:
        n = len(result.errors)
        console.stderr().print(f"[diag.error]build failed[/]: {n} error{'s' if n != 1 else ''}; `{out}` left untouched")
        sys.exit(1)
    m = result.manifest
    console.stdout().print(
        f"[result.ok]built[/] {len(m.data['passes'])} passes, {len(m.data['programs'])} programs, "
        f"{len(m.data['targets'])} targets → [result.path]{out / 'manifest.json'}[/]"
    )


@main.command()
@PACK_ARG
@click.option("--dot", is_flag=True, help="Print Graphviz DOT instead of a tree.")
@with_selection
@FORMAT_OPT
def graph(pack: Path, dot: bool, profile, defines, sub_bundle, dimension, fmt) -> None:
    """Print the include DAG of PACK."""
    from rich.tree import Tree

    from . import console
    from .build import resolve

    resolved, diags = resolve(pack, _selection(profile, defines, sub_bundle, dimension))
    report(diags.sorted(), pack, _fmt(fmt))
    if resolved is None:
        sys.exit(1)
    g = resolved.graph
    out = console.stdout()
    if dot:
        out.print(g.to_dot(), end="", markup=False, highlight=False)
    else:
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


@main.command()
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
@click.option("--no-cache", is_flag=True, help="Compile every program even if an identical one was compiled before.")
@click.option("--cache-dir", type=click.Path(file_okay=False, path_type=Path), default=None, help="Driver result cache folder.")
@click.option("--keep-unused", is_flag=True, help="Compile unused functions too (Iris removes them before compiling).")
def lint(pack: Path, profile, defines, sub_bundle, dimension, fmt, no_driver, all_profiles, options_mode,
         max_errors, no_cache, cache_dir, keep_unused) -> None:
    """Report every diagnostic of PACK: properties, includes, directives, fallbacks, pack rules, and
    GLSL compile + link errors from the real driver, each at its pack file and line."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from . import console
    from .lint.run import LintOptions, lint_pack

    opts = LintOptions(
        selection=_selection(profile, defines, sub_bundle, dimension),
        driver=not no_driver,
        all_profiles=all_profiles,
        options=options_mode,
        cache_dir=cache_dir,
        use_cache=not no_cache,
        iris_unused=not keep_unused,
    )
    err = console.stderr()
    with Progress(
        TextColumn("[progress.description]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        console=err, transient=True, disable=not err.is_terminal,
    ) as bar:
        task = bar.add_task("lint", total=None)

        def progress(what: str, i: int, n: int) -> None:
            bar.update(task, description=what[:60], completed=i, total=n)

        result = lint_pack(pack, opts, progress)
    fmt = _fmt(fmt)
    report(result.diagnostics, pack, fmt, max_errors)
    if fmt in ("full", "concise"):
        n_err = len(result.errors)
        n_warn = sum(1 for d in result.diagnostics if d.severity.value == "warning")
        how = f"{result.programs} program compiles ({result.compiled} compiled, {result.cached} cached) on {result.driver}" if result.driver else "no driver"
        variants = f", {len(result.variants)} selections" if len(result.variants) > 1 else ""
        style = "diag.error" if n_err else ("diag.warning" if n_warn else "result.ok")
        err.print(f"[{style}]{n_err} error{'s' if n_err != 1 else ''}, {n_warn} warning{'s' if n_warn != 1 else ''}[/] — {how}{variants}", markup=True, highlight=False)
    sys.exit(1 if result.errors else 0)


@main.command()
@click.argument("code", required=False)
def explain(code: str | None) -> None:
    """Explain a diagnostic CODE (or list every code)."""
    from rich.markdown import Markdown

    from . import console
    from .core.codes import registry

    reg = registry()
    out = console.stdout()
    if code is None:
        for c in sorted(reg):
            info = reg[c]
            out.print(f"{c}  {info.severity.value:<7}  {info.name:<28}  {info.summary}", markup=False)
        return
    info = reg.get(code.upper())
    if info is None:
        import difflib

        near = difflib.get_close_matches(code.upper(), list(reg), n=1)
        raise click.UsageError(f"Unknown code `{code}`" + (f"; did you mean `{near[0]}`?" if near else ""))
    md = (
        f"# {info.code} {info.name} ({info.severity.value})\n\n{info.summary}\n\n"
        f"## What it does\n{info.what}\n\n## Why\n{info.why}\n\n## Example\n```\n{info.example}\n```\n\n## Fix\n{info.fix}\n"
    )
    out.print(Markdown(md))


@main.command()
@click.argument("name")
@click.option("-o", "--out", "out", type=click.Path(path_type=Path), default=None, help="Folder to create (default: ./NAME).")
def new(name: str, out: Path | None) -> None:
    """Create a new Enigma ShaderBundle NAME that lints clean and renders."""
    from . import console
    from .scaffold import scaffold

    dest = out or Path(name)
    try:
        files = scaffold(dest, name)
    except (ValueError, FileExistsError) as exc:
        raise click.UsageError(str(exc)) from None
    console.stdout().print(f"[result.ok]created[/] {len(files)} files in [result.path]{dest}[/] — try `enigma-pack render {dest}`")


@main.command()
@PACK_ARG
@click.option("-o", "--out", "out", type=click.Path(path_type=Path), default=None, help="Keep OUT built (atomically) on every change.")
@click.option("--render", "render_to", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Re-render this PNG preview after every successful rebuild.")
@click.option("--size", "size", metavar="WxH", default="320x180", show_default=True, help="Preview size.")
@click.option("--interval", type=click.FloatRange(min=0.05), default=0.5, show_default=True, help="Seconds between polls.")
@click.option("--once", is_flag=True, help="Build once and exit (what a first iteration does).")
@with_selection
@FORMAT_OPT
def watch(pack: Path, out, render_to, size, interval, once, profile, defines, sub_bundle, dimension, fmt) -> None:
    """Rebuild PACK on every edit — only the programs the edit invalidates — and re-render the preview."""
    import time

    from . import console
    from .cli_render import parse_size
    from .watch import Watcher

    try:
        size_wh = parse_size(size)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--size") from None
    w = Watcher(pack, out, _selection(profile, defines, sub_bundle, dimension))
    outc = console.stdout()
    fmt = _fmt(fmt)

    def show(ev) -> None:
        report(ev.diagnostics, pack, fmt)
        what = "rebuilt" if ev.ok else "[diag.error]failed[/]"
        changed = (", ".join(ev.changed[:4]) + (" …" if len(ev.changed) > 4 else "")) if ev.changed else "initial build"
        outc.print(f"{what} in {ev.seconds:.2f}s — {changed}: {len(ev.invalidated)} programs invalidated, "
                   f"{ev.reflattened} stages re-flattened", highlight=False)
        if ev.ok and render_to is not None:
            _preview(w, render_to, size_wh, pack, fmt)

    show(w.start())
    if once:
        return
    outc.print(f"watching {pack} (Ctrl-C to stop)", highlight=False)
    try:
        while True:
            time.sleep(interval)
            ev = w.poll()
            if ev is not None:
                show(ev)
    except KeyboardInterrupt:
        outc.print("stopped", highlight=False)


def _preview(w, render_to: Path, size, pack: Path, fmt: str) -> None:
    import tempfile

    from . import console
    from .cli_render import _load_scene, _render_manifest
    from .core.diagnostics import Diagnostics
    from .manifest.build import build_manifest, dump
    from .pack import open_pack

    diags = Diagnostics()
    scene = _load_scene(None, diags)
    with tempfile.TemporaryDirectory(prefix="enigma-watch-") as tmp:
        dump(build_manifest(w._resolved, open_pack(pack).read_bytes), Path(tmp) / "m")
        try:
            image, rdiags = _render_manifest(Path(tmp) / "m", scene, size, pack, fmt)
        except SystemExit:
            return
    from enigma_runtime.capture import write_png

    write_png(image, render_to)
    console.stdout().print(f"preview → {render_to}", highlight=False)


from .cli_render import render as _render  # noqa: E402  (a command module; loads no GL until run)

main.add_command(_render)

from .cli_bench import bench as _bench  # noqa: E402

main.add_command(_bench)

from .cli_check import check as _check  # noqa: E402

main.add_command(_check)


if __name__ == "__main__":  # pragma: no cover
    main()
