"""Turn annotated `#define`/`const` lines into options, values into a selection, a selection into edits.

The format is Iris's: every line of every file of the include graph is scanned on
its own, *before* preprocessing, for

* ``#define NAME`` / ``//#define NAME`` (optionally followed by ``// comment``): a boolean option whose
  default is "not commented out";
* ``#define NAME VALUE // comment [a b c]``: a string option with an allowed-values list;
* ``const int|float|bool NAME = VALUE; // [a b c]`` for the configurable-const names of
  :data:`CONFIGURABLE_CONSTS`;
* ``#ifdef NAME`` / ``#ifndef NAME`` (nothing after the name): a reference. A boolean only becomes an
  option if its name is referenced somewhere in the pack.

Applying a selection edits those same lines in place (line numbers never move), and profiles
(``profile.NAME=...`` in the original ``shaders.properties``) are named sets of values.

The line scanner is a small cursor in the manner of Iris's ``ParsedString`` helpers; its quirks
(Java ``trim``, the number token, single-space splitting of allowed lists) are reproduced on purpose
because packs are written against them.

Modules: :mod:`.records` (the data), :mod:`.scan` (the line scanner), :mod:`.discovery` (options of
a pack), :mod:`.apply` (edits), :mod:`.profiles` and :mod:`.selection` (the values a build uses).
"""

from __future__ import annotations

from .apply import CHANGED_MARKER, apply_options
from .discovery import discover_options
from .profiles import parse_profiles
from .records import BoolOption, OptionSet, OptionValues, Profile, StringOption
from .scan import CONFIGURABLE_CONSTS
from .selection import macro_defines, resolve_selection

__all__ = [
    "CONFIGURABLE_CONSTS",
    "CHANGED_MARKER",
    "BoolOption",
    "StringOption",
    "OptionSet",
    "Profile",
    "OptionValues",
    "discover_options",
    "apply_options",
    "parse_profiles",
    "resolve_selection",
    "macro_defines",
]
