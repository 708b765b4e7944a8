"""Settle the option values of a build: defaults < profile < explicit values; and their macros.

:func:`resolve_selection` gives the :class:`~.records.OptionValues` a build uses;
:func:`macro_defines` turns them into the macros properties files are preprocessed with.
"""

from __future__ import annotations

from typing import Mapping

from ...core.diagnostics import Diagnostics, Span
from .apply import _bool_value
from .profiles import _check_allowed, _did_you_mean, _normalise_bool
from .records import OptionSet, OptionValues, Profile


def _defaults(options: OptionSet) -> dict[str, str]:
    values = {name: ("true" if o.default else "false") for name, o in options.booleans.items()}
    for name, o in options.strings.items():
        # Booleans and strings are separate namespaces; where a name is both, the boolean wins here
        # as it does in `OptionSet.get`.
        values.setdefault(name, o.default)
    return values


def _matching_profile(
    options: OptionSet, profiles: Mapping[str, Profile], values: Mapping[str, str]
) -> str | None:
    # Iris shows as "current" the first profile whose every known value holds, trying profiles with
    # more constraints first (stable, so ties keep file order).
    ranked = sorted(profiles.values(), key=lambda p: -len(p.values))
    for p in ranked:
        if all(values.get(k) == v for k, v in p.values.items() if options.get(k) is not None):
            return p.name
    return None


def resolve_selection(
    options: OptionSet,
    profiles: Mapping[str, Profile],
    *,
    profile: str | None,
    overrides: Mapping[str, str],
    diags: Diagnostics,
    override_span: Span | None = None,
) -> OptionValues:
    """Combine defaults, a profile and explicit values into the values a build uses.

    Precedence: defaults < profile < overrides (``-D NAME=VALUE``, ``shaderbundle.yml`` values).

    Args:
        options: The pack's options.
        profiles: The pack's profiles (:func:`parse_profiles`).
        profile: The profile asked for, or None. Without one, the profile the values match is
            reported (and its ``!program.*`` entries apply), as Iris does.
        overrides: Explicit values by option name.
        diags: Receives unknown names and bad values.
        override_span: Where the overrides come from, for their diagnostics (None for the CLI).

    Returns:
        The selection; a bad value is reported and the option keeps its lower-precedence value.
    """
    defaults = _defaults(options)
    values = dict(defaults)
    chosen: Profile | None = None
    if profile is not None:
        chosen = profiles.get(profile)
        if chosen is None:
            known = list(profiles)
            near = _did_you_mean(profile, known)
            diags.emit(
                "EP231",
                override_span,
                f"Unknown profile `{profile}`" + (f"; did you mean `{near}`?" if near else "")
                + (f" (profiles: {', '.join(known)})" if known else " (the pack defines no profiles)"),
                help=f"Did you mean `{near}`?" if near else None,
                notes=(
                    ("known profiles: " + ", ".join(f"`{p}`" for p in known),)
                    if known
                    else ("the pack defines no profiles",)
                ),
            )
        else:
            for name, value in chosen.values.items():
                if name in values:
                    values[name] = value

    for name, raw_value in overrides.items():
        value = raw_value.strip()
        if name in options.booleans:
            normalised = _normalise_bool(name, value, override_span, diags)
            if normalised is None:
                diags.emit(
                    "EP228",
                    override_span,
                    f"Boolean option `{name}` cannot be `{value}`",
                    help="Use `true` or `false`",
                )
                continue
            values[name] = normalised
        elif name in options.strings:
            _check_allowed(options.strings[name], value, override_span, diags)
            values[name] = value
        else:
            near = _did_you_mean(name, options.names())
            notes: tuple[str, ...] = ()
            if name in options.ambiguous:
                sites = ", ".join(f"`{s}`" for s in options.ambiguous[name])
                notes = (f"`{name}` is defined with different defaults ({sites}), so it is no option",)
            diags.emit(
                "EP230",
                override_span,
                f"Unknown option `{name}`" + (f"; did you mean `{near}`?" if near else ""),
                help=(f"Did you mean `{near}`? " if near else "")
                + "The options are under `options` in the built manifest.json",
                notes=notes,
            )

    if chosen is None and profile is None:
        matched = _matching_profile(options, profiles, values)
        chosen = profiles.get(matched) if matched is not None else None
    changed = {k: v for k, v in values.items() if v != defaults[k]}
    return OptionValues(
        values=values,
        profile=chosen.name if chosen is not None else None,
        disabled_programs=chosen.disabled_programs if chosen is not None else (),
        changed=changed,
    )


def macro_defines(options: OptionSet, selection: OptionValues) -> dict[str, str]:
    """The macros for preprocessing properties files (Iris's last preprocessing step).

    Every true boolean option is defined as ``1``; every string option as its value.

    Examples:
        >>> from enigma_pack.resolve.options import BoolOption
        >>> opts = OptionSet({"A": BoolOption("A", True, None, "define", ())}, {}, {})
        >>> macro_defines(opts, OptionValues({"A": "true"}, None, (), {}))
        {'A': '1'}
    """
    out: dict[str, str] = {}
    for name, opt in options.booleans.items():
        value = _bool_value(selection.values.get(name))
        if opt.default if value is None else value:
            out[name] = "1"
    for name, opt in options.strings.items():
        if name not in options.booleans:
            out[name] = selection.values.get(name, opt.default)
    return out
