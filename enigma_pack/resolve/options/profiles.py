"""Read the ``profile.*`` entries of the original ``shaders.properties`` into flattened profiles.

Also the value checks a profile and an explicit selection share (boolean spelling, allowed lists,
did-you-mean suggestions).
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Iterable, Sequence

from ...core.diagnostics import Diagnostics, Span
from ...parse.ast import PropEntry
from .records import OptionSet, Profile, StringOption


def _did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """The closest candidate: one equal but for case first (`high` → `HIGH`), else difflib's."""
    pool = sorted(set(candidates))
    same = [c for c in pool if c.lower() == name.lower()]
    if same:
        return same[0]
    folded = {c.lower(): c for c in pool}
    near = difflib.get_close_matches(name.lower(), sorted(folded), n=1, cutoff=0.6)
    return folded[near[0]] if near else None


@dataclass(frozen=True, slots=True)
class _Token:
    text: str
    span: Span


def _tokens(entry: PropEntry) -> list[_Token]:
    vs = entry.value_span
    single_line = vs.end_line is None or vs.end_line == vs.line
    out = []
    for m in re.finditer(r"\S+", entry.value):
        if single_line:
            span = Span(vs.path, vs.line, vs.column + m.start(), vs.line, vs.column + m.end())
        else:
            span = vs
        out.append(_Token(m.group(), span))
    return out


_MAX_PROFILE_DEPTH = 256


def parse_profiles(
    entries: Sequence[PropEntry], options: OptionSet, diags: Diagnostics
) -> dict[str, Profile]:
    """Read the ``profile.*`` entries of the original ``shaders.properties``.

    Tokens are split on runs of whitespace: ``!program.<prog>`` disables a program, ``profile.OTHER``
    inherits, ``!OPT`` sets false, ``OPT=val`` / ``OPT:val`` set a value, a bare ``OPT`` sets a
    boolean true. Inherited values come first and the profile's own tokens override them, later
    tokens overriding earlier ones.

    Args:
        entries: Every entry of the un-preprocessed file (other keys are ignored).
        options: The pack's options, to check names and values.
        diags: Receives unknown names, bad values and inheritance errors.

    Returns:
        Profiles by name, in first-occurrence order of their keys.
    """
    raw: dict[str, PropEntry] = {}
    for entry in entries:
        if not entry.key.startswith("profile."):
            continue
        name = entry.key[len("profile.") :]
        if not name:
            diags.emit(
                "EP237", entry.key_span, "Profile key `profile.` has no name", help="Write `profile.NAME=...`"
            )
            continue
        # Java properties: a repeated key keeps its first position and takes the last value, which
        # is exactly what re-assigning a dict key does.
        raw[name] = entry

    done: dict[str, Profile] = {}
    stack: list[str] = []

    def flatten(name: str) -> Profile:
        if name in done:
            return done[name]
        entry = raw[name]
        stack.append(name)
        values: dict[str, str] = {}
        disabled: list[str] = []
        inherits: list[str] = []
        own_values: dict[str, str] = {}
        own_disabled: list[str] = []
        for tok in _tokens(entry):
            t = tok.text
            if t.startswith("!program."):
                program = t[len("!program.") :]
                if program:
                    own_disabled.append(program)
            elif t.startswith("profile."):
                parent = t[len("profile.") :]
                if parent not in raw:
                    near = _did_you_mean(parent, raw)
                    diags.emit(
                        "EP234",
                        tok.span,
                        f"Profile `{name}` inherits unknown profile `{parent}`",
                        help=(
                            f"Did you mean `{near}`?" if near else f"Define it with a `profile.{parent}=` line"
                        ),
                    )
                elif parent in stack:
                    cycle = " -> ".join(f"`{p}`" for p in [*stack[stack.index(parent) :], parent])
                    diags.emit(
                        "EP232",
                        tok.span,
                        f"Profile inheritance cycle {cycle}",
                        help=f"Remove `profile.{parent}` from `profile.{name}`",
                    )
                elif len(stack) >= _MAX_PROFILE_DEPTH:
                    # Recursion would otherwise overflow Python's stack on a hostile chain.
                    diags.emit(
                        "EP232",
                        tok.span,
                        f"Profile `{name}` nests inheritance deeper than {_MAX_PROFILE_DEPTH} levels",
                        help="Flatten the profile chain",
                    )
                else:
                    inherited = flatten(parent)
                    inherits.append(parent)
                    values.update(inherited.values)
                    disabled.extend(inherited.disabled_programs)
            elif t.startswith("!"):
                _profile_value(t[1:], "false", tok.span, name, options, own_values, diags, negated=True)
            elif "=" in t or ":" in t:
                cut = t.find("=") if "=" in t else t.find(":")
                _profile_value(t[:cut], t[cut + 1 :], tok.span, name, options, own_values, diags)
            else:
                _profile_value(t, "true", tok.span, name, options, own_values, diags, bare=True)
        values.update(own_values)
        disabled.extend(own_disabled)
        stack.pop()
        profile = Profile(
            name=name,
            values=values,
            disabled_programs=tuple(dict.fromkeys(disabled)),
            span=entry.key_span,
            inherits=tuple(inherits),
        )
        done[name] = profile
        return profile

    for name in raw:
        flatten(name)
    return {name: done[name] for name in raw}


def _profile_value(
    opt_name: str,
    value: str,
    span: Span,
    profile: str,
    options: OptionSet,
    out: dict[str, str],
    diags: Diagnostics,
    *,
    negated: bool = False,
    bare: bool = False,
) -> None:
    if opt_name in options.booleans:
        if negated or bare:
            out[opt_name] = value
            return
        normalised = _normalise_bool(opt_name, value, span, diags)
        if normalised is None:
            diags.emit(
                "EP235",
                span,
                f"Profile `{profile}` gives boolean option `{opt_name}` the value `{value}`",
                help="Write `true` or `false`",
            )
            return
        out[opt_name] = normalised
        return
    option = options.strings.get(opt_name)
    if option is not None:
        if negated or bare:
            written = f"!{opt_name}" if negated else opt_name
            diags.emit(
                "EP236",
                span,
                f"`{written}` in profile `{profile}` names `{opt_name}`, which is not a boolean option",
                help=f"Write `{opt_name}=VALUE`",
            )
            return
        _check_allowed(option, value, span, diags)
        out[opt_name] = value
        return
    near = _did_you_mean(opt_name, options.names())
    notes = ()
    if opt_name in options.ambiguous:
        notes = (f"`{opt_name}` is defined with different defaults, so it is no option",)
    diags.emit(
        "EP233",
        span,
        f"Profile `{profile}` sets unknown option `{opt_name}`",
        help=f"Did you mean `{near}`?" if near else None,
        notes=notes,
    )


def _normalise_bool(name: str, value: str, span: Span | None, diags: Diagnostics) -> str | None:
    if value in ("true", "false"):
        return value
    if value in ("1", "0"):
        word = "true" if value == "1" else "false"
        diags.emit(
            "EP227",
            span,
            f"Boolean option `{name}` is given `{value}`; Iris only reads `true` or `false`",
            help=f"Write `{word}`",
        )
        return word
    return None


def _check_allowed(option: StringOption, value: str, span: Span | None, diags: Diagnostics) -> None:
    if value in option.allowed:
        return
    shown = ", ".join(f"`{v}`" for v in option.allowed if v)
    diags.emit(
        "EP229",
        span,
        f"Value `{value}` of option `{option.name}` is not in its allowed list",
        help=f"Use one of {shown}" if shown else None,
        notes=(f"`{option.name}` is declared at `{option.locations[0]}`",) if option.locations else (),
    )
