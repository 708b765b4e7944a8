"""The records of the option stage: discovered options, the option set, profiles and chosen values.

Plain data (no behaviour beyond lookups), frozen except the option set; :mod:`.discovery`,
:mod:`.profiles` and :mod:`.selection` produce them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ...core.diagnostics import Span


@dataclass(frozen=True, slots=True)
class BoolOption:
    """A boolean option: a `#define` that can be commented out, or a `const bool`.

    Attributes:
        name: The macro or const name.
        default: True when the defining line is not commented out (or the const says `true`).
        comment: The tooltip comment after `//`, or None when there is none (or it is empty).
        kind: ``"define"`` or ``"const"`` (of the first definition when merged).
        locations: Every defining line, in discovery order; the span covers the name.
    """

    name: str
    default: bool
    comment: str | None
    kind: str
    locations: tuple[Span, ...]


@dataclass(frozen=True, slots=True)
class StringOption:
    """An option with a value chosen from an allowed-values list (`#define` or int/float `const`).

    Attributes:
        name: The macro or const name.
        default: The value text as written on the defining line.
        allowed: The allowed values as Iris reads them: split on single spaces (so doubled spaces
            give empty entries), with the default appended when it is not listed.
        comment: The comment with the ``[...]`` list cut out, trimmed; None when that leaves nothing.
        kind: ``"define"`` or ``"const"`` (of the first definition when merged).
        locations: Every defining line, in discovery order; the span covers the name.
    """

    name: str
    default: str
    allowed: tuple[str, ...]
    comment: str | None
    kind: str
    locations: tuple[Span, ...]


@dataclass
class OptionSet:
    """Every option of a pack, after the reference filter and merging.

    Attributes:
        booleans: Boolean options by name.
        strings: String options by name (a separate namespace, as in Iris).
        references: Every ``#ifdef NAME`` / ``#ifndef NAME`` reference by name (options or not).
        ambiguous: Names dropped because their definitions disagree on the default, with every
            definition site; kept so a value given for such a name can be explained.
    """

    booleans: dict[str, BoolOption]
    strings: dict[str, StringOption]
    references: dict[str, tuple[Span, ...]]
    ambiguous: dict[str, tuple[Span, ...]] = field(default_factory=dict)

    def get(self, name: str) -> BoolOption | StringOption | None:
        """The option called ``name`` (booleans first), or None."""
        return self.booleans.get(name) or self.strings.get(name)

    def names(self) -> list[str]:
        """Every option name, booleans first, in discovery order."""
        return list(dict.fromkeys([*self.booleans, *self.strings]))


@dataclass(frozen=True, slots=True)
class Profile:
    """One ``profile.NAME`` of ``shaders.properties``, inheritance already flattened.

    Attributes:
        name: The part of the key after ``profile.``.
        values: Option name -> value (``"true"``/``"false"`` for booleans); only known options.
        disabled_programs: Programs switched off by ``!program.<name>``, inherited ones first.
        span: The key of the entry.
        inherits: The profiles named by ``profile.OTHER`` tokens that exist, in token order.
    """

    name: str
    values: dict[str, str]
    disabled_programs: tuple[str, ...]
    span: Span
    inherits: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class OptionValues:
    """The option values a build uses (what :func:`~.selection.resolve_selection` settles on).

    Attributes:
        values: Every option name -> effective value (``"true"``/``"false"`` for booleans).
        profile: The profile in effect: the one asked for, else the one the values match (as Iris
            shows it), else None.
        disabled_programs: Programs that profile switches off.
        changed: The values that differ from the defaults.
    """

    values: dict[str, str]
    profile: str | None
    disabled_programs: tuple[str, ...]
    changed: dict[str, str]
