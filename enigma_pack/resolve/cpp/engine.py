"""Drive the preprocessor over source lines: the line loop, conditionals and each directive's effect.

:class:`Preprocessor` is the public entry point (see the package docstring for the two modes); it
owns a :class:`~.macros.MacroTable` for definitions and expansion and calls the include callback for
``#include``. Its result is a :class:`PreprocessResult`: active lines with origins and their
expanded text.

Conditionals follow Iris, which splices every ``#include`` before it preprocesses the program once:
the stack of open conditionals is one stack for the whole run, so an included file's ``#endif`` may
close an ``#if`` of its includer (and an ``#if`` may open in one file and close in another). An
``#include`` on an inactive line is handed to the ``skipped_include`` callback, whose lines are spliced
inactive: their conditional directives still count, as they do in Iris. What has nothing to close
or is never closed is tolerated as Iris's preprocessors tolerate it, with a warning: a stray
``#elif``/``#else``/``#endif`` is ignored (EP193), and a conditional still open at the end of input is
closed there (EP194), so the lines of the branch taken so far are kept.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

from ...core.diagnostics import Diagnostics, Span
from ...parse.ast import SourceLine
from .directives import _CONDITIONALS, KNOWN_DIRECTIVES, _column_span, parse_directive
from .ifexpr import evaluate_condition
from .macros import Macro, MacroTable, _spelling
from .scan import Directive, scan_of
from .tokens import _body_tokens

IncludeFn = Callable[[str, SourceLine], "list[SourceLine] | None"]

MODES = ("glsl", "properties")
_MAX_INCLUDE_DEPTH = 100


@dataclass(frozen=True, slots=True)
class PreprocessResult:
    """What :meth:`Preprocessor.process` returns.

    ``lines`` and ``expanded`` have the same length: ``expanded[i]`` is ``lines[i].text`` with every
    macro expanded (with the macro table as it stood at that line).
    """

    lines: list[SourceLine]
    expanded: list[str]
    macros: dict[str, Macro]
    version: list[SourceLine]
    extensions: list[SourceLine]


@dataclass(slots=True)
class _Cond:
    word: str
    opener: Span
    parent_active: bool
    taking: bool
    taken: bool
    seen_else: bool = False
    #: The directive that opened the current branch (`#elif`/`#else`), None while in the first one.
    branch: tuple[str, Span] | None = None


class Preprocessor:
    """A C-like preprocessor over :class:`SourceLine` sequences.

    Args:
        defines: Object-like macros defined before the first line (environment and option values).
            Values are taken as they are; ``properties_pp`` turns empty values into ``1``.
        diags: Collector for every problem found (EP125–EP138, EP190–EP198).
        mode: ``"glsl"`` or ``"properties"`` (see the package docstring).
        include: Called for an active ``#include`` with the target (quotes or angle brackets
            removed) and the directive line; returns the lines to splice in, or None when the
            include failed and the callback already reported it.
        skipped_include: Called the same way for an ``#include`` on an inactive line (glsl mode);
            the lines it returns are spliced with the conditional state as it stands, so they start
            inactive but their conditional directives count (None or ``[]``: nothing to splice).
            Without it, an inactive ``#include`` is dropped.
        max_expansion_depth: Deepest macro nesting allowed before EP133.
        memo: A :class:`~.subtrees.StageMemo` (glsl mode): included subtrees are replayed from it
            where their starting state allows, with the same result.

    The macro table survives :meth:`process`, so a header can be processed before a program.
    """

    def __init__(
        self,
        defines: Mapping[str, str],
        diags: Diagnostics,
        *,
        mode: str = "glsl",
        include: IncludeFn | None = None,
        skipped_include: IncludeFn | None = None,
        max_expansion_depth: int = 64,
        memo=None,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, not {mode!r}")
        self.diags = diags
        self.mode = mode
        self.include = include
        self.skipped_include = skipped_include
        #: A :class:`~.subtrees.StageMemo` that processes included files (replaying what it can).
        self.memo = memo
        self._glsl = mode == "glsl"
        self._table = MacroTable(diags, glsl=self._glsl, max_expansion_depth=max_expansion_depth)
        self._reset_run()
        for name, value in defines.items():
            self._table.define_env(name, value)

    # ----------------------------------------------------------------------------------------- API

    @property
    def macros(self) -> dict[str, Macro]:
        return self._table.macros

    @property
    def max_expansion_depth(self) -> int:
        return self._table.max_expansion_depth

    @max_expansion_depth.setter
    def max_expansion_depth(self, depth: int) -> None:
        self._table.max_expansion_depth = depth

    def process(self, lines: Sequence[SourceLine]) -> PreprocessResult:
        """Preprocess ``lines`` (one file, includes spliced in through the callback).

        Returns:
            The active lines with origins, their expanded text, the macro table at the end, and (in
            glsl mode) the active ``#version``/``#extension`` lines, which are not in ``lines``.
        """
        self._reset_run()
        self._table.version = None
        self._process(lines, 0)
        self._close_unterminated()
        result = PreprocessResult(
            lines=self._out_lines,
            expanded=self._out_expanded,
            macros=dict(self._table.macros),
            version=self._out_version,
            extensions=self._out_extensions,
        )
        self._reset_run()
        return result

    def expand(self, text: str) -> str:
        """Expand every macro in ``text`` with the current macro table (comments and strings kept)."""
        return self._table.expand_text(text, None, False)

    def evaluate(self, expr: str, at: SourceLine) -> int:
        """Evaluate an ``#if`` expression; errors are reported at ``at`` and give 0.

        A floating-point result is returned as its truth value (1 or 0).
        """
        value = evaluate_condition(self._table, expr, at.span, "if", self.diags)
        if value is None:
            return 0
        if isinstance(value, float):
            return int(value != 0.0)
        return value

    # ----------------------------------------------------------------------------------- the loop

    def _reset_run(self) -> None:
        self._conds: list[_Cond] = []
        self._on = True
        self._out_lines: list[SourceLine] = []
        self._out_expanded: list[str] = []
        self._out_version: list[SourceLine] = []
        self._out_extensions: list[SourceLine] = []
        self._table.new_run()

    def _process(self, lines: Sequence[SourceLine], depth: int) -> None:
        scan = scan_of(lines, self._glsl)
        table = self._table
        glsl = self._glsl
        for item in scan.items:
            if item.__class__ is not tuple:
                self._directive(item, depth)
            elif self._on:
                line, in_comment, idents = item
                text = line.text
                expanded = table.expand_line(text, idents, line, in_comment)
                if not glsl and expanded != text:
                    line = SourceLine(expanded, line.path, line.line)
                self._out_lines.append(line)
                self._out_expanded.append(expanded)
        if scan.unterminated is not None:
            self.diags.emit(
                "EP138", scan.unterminated.span, "Unterminated block comment: `/*` is never closed",
                help="Close the comment with `*/`",
            )

    def _emit_kept(self, group: Sequence[SourceLine]) -> None:
        for line in group:
            self._out_lines.append(line)
            self._out_expanded.append(line.text)

    def _directive(self, d: Directive, depth: int) -> None:
        """Handle one (possibly continued) directive."""
        word = d.word
        if word in _CONDITIONALS:
            self._conditional(word, d.clean, d.rest, d.span)
            return
        if not self._on:
            if word == "include" and self.skipped_include is not None:
                self._skipped_include(d.group, d.rest, depth)
            return
        handler = _HANDLERS.get(word)
        if (
            handler is None
            or (not word and d.clean[1:].strip())  # `#` followed by something that is not a word
            or (not self._glsl and word in ("version", "extension"))
        ):
            self._unknown_directive(word, d.clean, d.span)
        else:
            handler(self, d.group, d.clean, d.rest, d.span, depth)

    # ---------------------------------------------------------------------------- conditionals

    def _close_unterminated(self) -> None:
        """EP194 for each conditional still open at the end of input; Iris closes them there."""
        where = "program (includes spliced)" if self._glsl else "file"
        for cond in self._conds:
            branch = f"`#{cond.branch[0]}` at {cond.branch[1]}" if cond.branch else f"`#{cond.word}`"
            taken, kept = ("taken", "kept") if cond.taking else ("not taken", "dropped")
            self.diags.emit(
                "EP194", cond.opener,
                f"`#{cond.word}` is never closed: no `#endif` before the end of the {where}; "
                "Iris closes it at the end of input",
                help="Add the missing `#endif` where the conditional should end",
                notes=[(
                    f"The branch open at the end (from {branch}) is {taken}: its lines up to the end "
                    f"are {kept}, as if `#endif` were the last line"
                )],
            )

    def _set_on(self) -> None:
        self._on = not self._conds or self._conds[-1].taking

    def _conditional(self, word: str, clean: str, rest: str, span: Span) -> None:
        if word in ("if", "ifdef", "ifndef"):
            parent = self._on
            value = False
            if parent:
                value = self._eval_if(rest, span) if word == "if" else self._eval_ifdef(word, clean, span)
            self._conds.append(_Cond(word, span, parent, parent and value, parent and value))
            self._set_on()
            return
        if not self._conds:
            scope = "program, includes counted" if self._glsl else "file"
            self.diags.emit(
                "EP193", span,
                f"`#{word}` without a matching `#if` (none is open at this point of the {scope}); "
                "it is ignored, as Iris ignores it",
                help=f"Remove the `#{word}`, or add the `#if` it belongs to",
            )
            return
        cond = self._conds[-1]
        if word == "endif":
            if rest and cond.parent_active:
                self._extra_tokens(word, rest, span)
            self._conds.pop()
            self._set_on()
            return
        cond.branch = (word, span)
        if cond.seen_else:
            self.diags.emit(
                "EP195", span, f"`#{word}` after `#else`",
                help="Move this branch before the `#else`",
                notes=[f"The `#else` belongs to the conditional opened at {cond.opener}"],
            )
            cond.taking = False
            self._set_on()
            return
        if word == "else":
            if rest and cond.parent_active:
                self._extra_tokens(word, rest, span)
            cond.seen_else = True
            cond.taking = cond.parent_active and not cond.taken
            cond.taken = True
        else:  # elif: evaluated only when no earlier branch was taken
            cond.taking = False
            if cond.parent_active and not cond.taken:
                cond.taking = self._eval_if(rest, span, "elif")
                cond.taken = cond.taking
        self._set_on()

    def _eval_if(self, expr: str, span: Span, word: str = "if") -> bool:
        if not expr:
            self.diags.emit("EP191", span, f"Missing expression after `#{word}`", help="Write a condition")
            return False
        value = evaluate_condition(self._table, expr, span, word, self.diags)
        return bool(value) if value is not None else False

    def _eval_ifdef(self, word: str, clean: str, span: Span) -> bool:
        parsed = parse_directive(clean)
        if parsed.error is not None or parsed.name is None:
            self.diags.emit(
                "EP137",
                _column_span(span, parsed.error_column),
                parsed.error or f"Missing macro name after `#{word}`",
                help="Write one macro name after the directive",
            )
            return False
        if parsed.body:
            self._extra_tokens(word, parsed.body, span)
        defined = self._table.is_defined(parsed.name)
        return defined if word == "ifdef" else not defined

    def _extra_tokens(self, word: str, rest: str, span: Span) -> None:
        self.diags.emit(
            "EP129", span, f"Extra text after `#{word}` is ignored: `{rest}`",
            help="Remove the text or turn it into a comment",
        )

    # -------------------------------------------------------------------------- other directives

    def _do_define(self, group, clean, rest, span, depth) -> None:
        parsed = parse_directive(clean)
        if self._glsl:
            self._emit_kept(group)
        if parsed.error is not None:
            where = _column_span(span, parsed.error_column)
            if parsed.missing_space:
                self.diags.emit(
                    "EP135", where, parsed.error, help=f"Put a space between `{parsed.name}` and its value",
                )
            else:
                self.diags.emit(
                    "EP125", where, parsed.error,
                    help="Write `#define NAME value` or `#define NAME(a, b) value`",
                )
                return
        if parsed.name is None:
            return
        tokens = _body_tokens(parsed.body, parsed.params)
        if tokens and (tokens[0][0] == "#" or tokens[-1][0] == "#"):
            self.diags.emit(
                "EP125", span, f"`##` cannot start or end the body of macro `{parsed.name}`",
                help="Put a token on both sides of `##`",
            )
            return
        self._table.check_reserved(parsed.name, span, "define")
        macro = Macro(parsed.name, parsed.params, parsed.body, group[0], tokens)
        old = self._table.macros.get(parsed.name)
        if old is not None and (old.params != macro.params or _spelling(old) != _spelling(macro)):
            where = f"at {old.origin.span}" if old.origin else "in the environment defines"
            self.diags.emit(
                "EP126", span, f"Macro `{parsed.name}` redefined with a different value",
                help=f"Add `#undef {parsed.name}` before redefining it",
                notes=[f"The previous definition is {where}"],
            )
        self._table.macros[parsed.name] = macro
        if self.memo is not None:
            self.memo.defined(parsed.name, macro)

    def _do_undef(self, group, clean, rest, span, depth) -> None:
        parsed = parse_directive(clean)
        if self._glsl:
            self._emit_kept(group)
        if parsed.error is not None or parsed.name is None:
            self.diags.emit(
                "EP137",
                _column_span(span, parsed.error_column),
                parsed.error or "Missing macro name after `#undef`",
                help="Write one macro name after `#undef`",
            )
            return
        if parsed.body:
            self._extra_tokens("undef", parsed.body, span)
        self._table.check_reserved(parsed.name, span, "undef")
        self._table.undefine(parsed.name)
        if self.memo is not None:
            self.memo.defined(parsed.name, None)

    def _skipped_include(self, group: list[SourceLine], rest: str, depth: int) -> None:
        """Splice an inactive ``#include`` (silently: its line is not compiled, only its conditionals count)."""
        target = _include_target(rest)
        if not target or depth >= _MAX_INCLUDE_DEPTH or self.skipped_include is None:
            return
        included = self.skipped_include(target, group[0])
        if included:
            self._process(included, depth + 1)

    def _do_include(self, group, clean, rest, span, depth) -> None:
        target = _include_target(rest)
        if not target:
            self.diags.emit(
                "EP137", span, "`#include` needs a file name", help='Write `#include "path/to/file.glsl"`'
            )
            return
        if self.include is None:
            self.diags.emit(
                "EP131", span, f"`#include \"{target}\"` cannot be followed here and is dropped",
                help="Move the shared text into the file itself",
            )
            return
        if depth >= _MAX_INCLUDE_DEPTH:
            self.diags.emit(
                "EP132", span, f"Includes nested deeper than {_MAX_INCLUDE_DEPTH} levels",
                help="Check for an include cycle",
            )
            return
        included = self.include(target, group[0])
        if included is not None:
            if self.memo is not None:
                self.memo.run(self, included, depth + 1)
            else:
                self._process(included, depth + 1)

    def _do_version(self, group, clean, rest, span, depth) -> None:
        if self.memo is not None:
            self.memo.taint()  # `__VERSION__` and the first-`#version` rule read what this sets
        if self._out_version:
            self.diags.emit(
                "EP136", span, "More than one active `#version` line",
                help="Keep one `#version` line per program",
                notes=[f"The first one is at {self._out_version[0].span}"],
            )
        else:
            number = re.match(r"\d+", rest)
            self._table.version = number.group() if number else None
        self._out_version.extend(group)

    def _do_extension(self, group, clean, rest, span, depth) -> None:
        self._out_extensions.extend(group)

    def _do_pragma(self, group, clean, rest, span, depth) -> None:
        self._emit_kept(group)

    def _do_line(self, group, clean, rest, span, depth) -> None:
        self.diags.emit(
            "EP130", span, "`#line` is dropped: it would break the source map",
            help="Remove the `#line` directive",
        )

    def _do_error(self, group, clean, rest, span, depth) -> None:
        message = f"`#error` directive: {rest}" if rest else "`#error` directive reached"
        self.diags.emit("EP190", span, message)

    def _do_warning(self, group, clean, rest, span, depth) -> None:
        message = f"`#warning` directive: {rest}" if rest else "`#warning` directive reached"
        self.diags.emit("EP197", span, message)

    def _do_null(self, group, clean, rest, span, depth) -> None:
        pass  # `#` alone is the null directive: allowed and meaningless

    def _unknown_directive(self, word: str, clean: str, span: Span) -> None:
        if not word:
            self.diags.emit(
                "EP128", span, f"Invalid preprocessor directive `{clean[:40]}`",
                help="Start the line with a directive word after `#`",
            )
            return
        known = [w for w in KNOWN_DIRECTIVES if self._glsl or w not in ("version", "extension")]
        close = difflib.get_close_matches(word, known, n=1)
        self.diags.emit(
            "EP128", span, f"Unknown preprocessor directive `#{word}`; the line is dropped",
            help=f"Use `#{close[0]}`, the closest directive" if close else "Make the line a comment",
        )


def _include_target(rest: str) -> str:
    """The file an ``#include`` names: its operand without the quotes or angle brackets."""
    if len(rest) >= 2 and (rest[0], rest[-1]) in (('"', '"'), ("<", ">")):
        return rest[1:-1].strip()
    return rest


_HANDLERS: dict[str, Callable] = {
    "define": Preprocessor._do_define,
    "undef": Preprocessor._do_undef,
    "include": Preprocessor._do_include,
    "version": Preprocessor._do_version,
    "extension": Preprocessor._do_extension,
    "pragma": Preprocessor._do_pragma,
    "line": Preprocessor._do_line,
    "error": Preprocessor._do_error,
    "warning": Preprocessor._do_warning,
    "": Preprocessor._do_null,
}
