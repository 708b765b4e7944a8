"""Find the options of a pack: every line of every file scanned, then references filtered and merged.

A boolean only becomes an option if its name is referenced (a bare ``#ifdef NAME``) somewhere in the
pack; definitions that disagree on the default drop the name (EP220).
"""

from __future__ import annotations

from typing import Mapping, Sequence

from ...core.diagnostics import Diagnostics, Span
from .records import BoolOption, OptionSet, StringOption
from .scan import _LineOption, _scan_line, _strip_terminator


def _span(path: str, line: int, start: int, end: int) -> Span:
    return Span(path, line, start + 1, line, end + 1)



def discover_options(files: Mapping[str, Sequence[str]], diags: Diagnostics) -> OptionSet:
    """Find every option of a pack in its raw (un-preprocessed) sources.

    Args:
        files: Pack-relative path -> raw lines, for every file of the include graph.
        diags: Receives near-miss notes, ambiguity warnings and unreferenced-toggle notes.

    Returns:
        The merged options; a name whose definitions disagree on the default is left out.
    """
    candidates: list[tuple[_LineOption, Span]] = []
    references: dict[str, list[Span]] = {}
    near: dict[str, list[tuple[Span, str]]] = {}
    for path, lines in files.items():
        for index, raw in enumerate(lines):
            text, _ = _strip_terminator(raw)
            scan = _scan_line(text)
            lineno = index + 1
            if scan.option is not None:
                candidates.append((scan.option, _span(path, lineno, scan.option.start, scan.option.end)))
            if scan.reference is not None:
                name, start, end = scan.reference
                references.setdefault(name, []).append(_span(path, lineno, start, end))
            for name, start, end, how in scan.near_references:
                near.setdefault(name, []).append((_span(path, lineno, start, end), how))
            if scan.problem is not None:
                p = scan.problem
                diags.emit(p.code, _span(path, lineno, p.start, p.end), p.message, help=p.help)

    bool_groups: dict[str, list[tuple[_LineOption, Span]]] = {}
    string_groups: dict[str, list[tuple[_LineOption, Span]]] = {}
    unreferenced: dict[str, tuple[_LineOption, Span]] = {}
    for opt, span in candidates:
        if opt.is_bool:
            if opt.name in references:
                bool_groups.setdefault(opt.name, []).append((opt, span))
            else:
                unreferenced.setdefault(opt.name, (opt, span))
        else:
            string_groups.setdefault(opt.name, []).append((opt, span))

    for name, (opt, span) in unreferenced.items():
        # Only lines that look like user-facing toggles (commented out, or with a tooltip) are worth
        # a note; internal flags tested with `#if defined` are normal GLSL.
        if name in near and (opt.commented or opt.comment is not None):
            site, how = near[name][0]
            diags.emit(
                "EP226",
                span,
                f"`{name}` is no option: the pack never tests it with a bare "
                f"`#ifdef {name}` or `#ifndef {name}`",
                help=f"Add a line `#ifdef {name}` with nothing after the name where it is tested",
                notes=(f"`{site}` tests it with {how}, which does not count",),
            )

    ambiguous: dict[str, tuple[Span, ...]] = {}
    booleans: dict[str, BoolOption] = {}
    for name, group in bool_groups.items():
        merged = _merge(name, group, diags, ambiguous)
        if merged is not None:
            first, comment, locations = merged
            booleans[name] = BoolOption(name, first.default == "true", comment, first.kind, locations)
    strings: dict[str, StringOption] = {}
    for name, group in string_groups.items():
        merged = _merge(name, group, diags, ambiguous)
        if merged is not None:
            first, comment, locations = merged
            strings[name] = StringOption(name, first.default, first.allowed, comment, first.kind, locations)
    return OptionSet(
        booleans=booleans,
        strings=strings,
        references={k: tuple(v) for k, v in references.items()},
        ambiguous=ambiguous,
    )


def _merge(
    name: str,
    group: list[tuple[_LineOption, Span]],
    diags: Diagnostics,
    ambiguous: dict[str, tuple[Span, ...]],
) -> tuple[_LineOption, str | None, tuple[Span, ...]] | None:
    first = group[0][0]
    locations = tuple(dict.fromkeys(span for _, span in group))
    if any(opt.default != first.default for opt, _ in group):
        # Iris drops the name on the first conflict but re-adds it if a third definition follows.
        # We deliberately keep it dropped: a pack author expects a conflict to stay a conflict, and
        # whether the option exists must not depend on the order files happen to be scanned in.
        ambiguous[name] = locations
        notes = tuple(f"`{span}` defaults to `{opt.default}`" for opt, span in group)
        diags.emit(
            "EP220",
            group[0][1],
            f"Option `{name}` has different defaults in different places, so it is no option",
            help=f"Give `{name}` the same default everywhere, or rename one of them",
            notes=notes,
        )
        return None
    comment = next((opt.comment for opt, _ in group if opt.comment is not None), None)
    return first, comment, locations
