"""Run the C-like preprocessor over source lines: conditionals, macros and includes in, active lines out.

One engine serves GLSL programs and (``mode="properties"``) Iris properties files. It is line based:
every output line is a :class:`SourceLine` that still names the file and line it came from, so later
stages (directive readers, the flattener's source map) never lose the origin.

Differences between the modes:

============================  ===============================  ==================================
                              ``glsl``                         ``properties``
============================  ===============================  ==================================
text lines in ``lines``       verbatim (the driver expands)    macro-expanded (Iris §1.1 step 6)
``#define`` / ``#undef``      kept in ``lines``                dropped
``#version`` / ``#extension`` hoisted into the result          unknown directive
``__LINE__`` and friends      predefined                       not defined
============================  ===============================  ==================================

Only directive lines and ``#if`` expressions go through lark (``grammars/ppline.lark`` and
``grammars/ppexpr.lark``, both cached by text); ordinary text is scanned with compiled regexes, and a
line is tokenized only when it names a macro or holds a comment that can change the comment state.

Conditionals span includes, as in Iris (which splices every ``#include`` first): one stack of open
conditionals serves the whole run, and an ``#include`` on an inactive line can still be spliced so
its conditional directives count (see :mod:`.engine`). A stray ``#elif``/``#else``/``#endif`` is
ignored and a conditional open at the end of input is closed there, each with a warning.

Macro expansion follows the C rules: arguments are fully expanded before substitution (except
operands of ``#`` and ``##``), the result is rescanned together with the rest of the line, and each
token carries the set of macro names that produced it (a "hide set"), so a macro never expands
inside its own expansion. Expansion works within one line: a function-like invocation whose ``)``
is on a later line is left unexpanded. Work is bounded (nesting depth, tokens per line, tokens per
run), so hostile input ends with a diagnostic instead of a hang.

Modules: :mod:`.tokens` (lexing and comment scanning), :mod:`.directives` (directive lines),
:mod:`.ifexpr` (``#if`` evaluation), :mod:`.macros` (the macro table and expansion), :mod:`.scan`
(each file's context-free scan, made once per file, and the balanced-conditionals fact read from
it) and :mod:`.engine` (the line loop, the directives' effects and the public :class:`Preprocessor`).
"""

from __future__ import annotations

from .directives import DirectiveLine, parse_directive
from .directives import _ppline_parser as _ppline_parser  # grammar loaders: tests/test_grammars.py
from .engine import Preprocessor, PreprocessResult
from .ifexpr import _ppexpr_parser as _ppexpr_parser
from .scan import conditionals_balanced
from .macros import Macro

__all__ = [
    "DirectiveLine",
    "Macro",
    "PreprocessResult",
    "Preprocessor",
    "conditionals_balanced",
    "parse_directive",
]
