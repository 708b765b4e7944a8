"""The ``enigma-pack`` command line (click + rich): argv turns into a service call, its result into
output and an exit status.

Exit codes: 0 success (warnings allowed), 1 the pack has errors (or a check case failed), 2 usage
errors (click's), 3 an internal error (a bug in enigma-pack: the traceback goes to stderr).

:data:`COMMANDS` is the one table of commands. A command's module is imported only when the command
runs (or prints its own ``--help``), so ``enigma-pack --help`` stays fast and ``build``, ``graph``,
``explain`` and ``lint --no-driver`` never import moderngl.
"""

from __future__ import annotations

import importlib
import sys
import traceback

import click

from .. import __version__

__all__ = ["COMMANDS", "main"]

#: Command name -> ("module:function" of its click command, the summary opening its help). The
#: summary lives only here: ``enigma-pack --help`` lists it without importing the command, and
#: :func:`enigma_pack.cli.common.command` puts it at the top of the command's own ``--help``.
COMMANDS: dict[str, tuple[str, str]] = {
    "bench": ("enigma_pack.cli.bench:bench",
              ("Measure every quality profile of PACK (default: EnigmaDefault): per-pass GPU ms and how far each "
               "profile's image is from the reference profile's (the speed/accuracy trade).")),
    "build": ("enigma_pack.cli.build:build",
              "Compile PACK into OUT/manifest.json plus flattened programs in OUT/programs/."),
    "check": ("enigma_pack.cli.check:check",
              ("CI gate: lint PACK, build each profile, render each scene and compare with the goldens; write a "
               "report.")),
    "explain": ("enigma_pack.cli.misc:explain", "Explain a diagnostic CODE (or list every code)."),
    "graph": ("enigma_pack.cli.build:graph", "Print the include DAG of PACK."),
    "lint": ("enigma_pack.cli.lint:lint",
             ("Report every diagnostic of PACK: properties, includes, directives, fallbacks, pack rules, and GLSL "
              "compile + link errors from the real driver, each at its pack file and line.")),
    "new": ("enigma_pack.cli.misc:new", "Create a new pack NAME (Enigma ShaderBundle or Iris layout) that lints clean and renders."),
    "render": ("enigma_pack.cli.render:render",
               "Render one frame of PACK (default: EnigmaDefault, else the engine pack) to a PNG."),
    "watch": ("enigma_pack.cli.watch:watch",
              "Rebuild PACK on every edit — only the programs the edit invalidates — and re-render the preview."),
}

#: Exit status of an internal error (a bug, not a problem of the pack or the command line).
INTERNAL_ERROR = 3


class _LazyGroup(click.Group):
    """A group whose commands live in :data:`COMMANDS` and load on first use; any exception that is
    not click's own (or an exit) is an internal error: traceback on stderr, exit status 3."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        entry = COMMANDS.get(cmd_name)
        if entry is None:
            return None
        module, _, attr = entry[0].partition(":")
        return getattr(importlib.import_module(module), attr)

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        # The listing comes from the table: printing it must not import every command.
        limit = formatter.width - 6 - max(len(name) for name in COMMANDS)
        rows = [(name, click.Command(name, help=help).get_short_help_str(limit))
                for name, (_, help) in sorted(COMMANDS.items())]
        with formatter.section("Commands"):
            formatter.write_dl(rows)

    def main(self, *args, **kwargs):
        try:
            return super().main(*args, **kwargs)
        except (click.exceptions.ClickException, click.exceptions.Abort, click.exceptions.Exit):
            raise  # only reaches here with standalone_mode=False
        except Exception as exc:  # noqa: BLE001 - every other exception is a bug, reported as one
            print(f"enigma-pack: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
            traceback.print_exc(file=sys.stderr)
            print("This is a bug in enigma-pack, not a problem of the pack; please report it with the "
                  "traceback above.", file=sys.stderr)
            sys.exit(INTERNAL_ERROR)


@click.group(cls=_LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="enigma-pack")
def main() -> None:
    """enigma-pack: build, lint and render shader packs (Enigma ShaderBundles and Iris/OptiFine packs)."""


if __name__ == "__main__":  # pragma: no cover
    main()
