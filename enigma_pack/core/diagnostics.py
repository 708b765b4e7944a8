"""Diagnostics: spans, coded messages and a collector; user errors are diagnostics, never exceptions.

Every user-facing problem is a :class:`Diagnostic` with a registered code (see ``codes/*.yaml``), a
severity, a message and a :class:`Span` pointing into the pack. Stages append to a
:class:`Diagnostics` collector and keep going; the CLI decides how to print and which exit code to use.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Iterable, Iterator

from .codes import lookup
from .severity import Severity


@dataclass(frozen=True, slots=True)
class Span:
    """A place in a pack: pack-relative POSIX path, 1-based line and column, optional end.

    Examples:
        >>> str(Span("shaders/program/composite.fsh", 3, 1))
        'shaders/program/composite.fsh:3:1'
    """

    path: str
    line: int = 1
    column: int = 1
    end_line: int | None = None
    end_column: int | None = None

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}"

    def __reduce__(self):
        # Pickled as a plain constructor call: the build cache loads tens of thousands of spans,
        # and the dataclass default (a state dict set field by field) is 3× slower to load.
        return (Span, (self.path, self.line, self.column, self.end_line, self.end_column))

    def shifted(self, line_offset: int = 0, column_offset: int = 0) -> "Span":
        """The span moved by a line offset (and, on its first line, a column offset)."""
        end_line = None if self.end_line is None else self.end_line + line_offset
        return replace(
            self,
            line=self.line + line_offset,
            column=self.column + column_offset,
            end_line=end_line,
            end_column=self.end_column,
        )

    def to_json(self) -> dict:
        d = {"path": self.path, "line": self.line, "column": self.column}
        if self.end_line is not None:
            d["end_line"] = self.end_line
        if self.end_column is not None:
            d["end_column"] = self.end_column
        return d


@dataclass(frozen=True, slots=True)
class Diagnostic:
    code: str
    severity: Severity
    message: str
    span: Span | None = None
    help: str | None = None
    notes: tuple[str, ...] = ()

    def concise(self) -> str:
        where = str(self.span) if self.span else "<pack>"
        return f"{where}: {self.code} {self.message}"

    def sort_key(self) -> tuple:
        s = self.span
        return (
            s.path if s else "",
            s.line if s else 0,
            s.column if s else 0,
            self.code,
            self.message,
        )

    def to_json(self) -> dict:
        return {
            "code": self.code,
            "severity": self.severity.value,
            "message": self.message,
            "span": self.span.to_json() if self.span else None,
            "help": self.help,
            "notes": list(self.notes),
        }


class Diagnostics:
    """An ordered collector of diagnostics. Stages append; nobody raises for user errors.

    ``emit`` takes the severity from the code registry, so a code always has one severity
    (a caller may downgrade/upgrade explicitly with ``severity=``).
    """

    def __init__(self) -> None:
        self._items: list[Diagnostic] = []
        self._seen: set[tuple] = set()

    def emit(
        self,
        code: str,
        span: Span | None,
        message: str,
        *,
        help: str | None = None,
        notes: Iterable[str] = (),
        severity: Severity | None = None,
    ) -> Diagnostic:
        info = lookup(code)
        sev = severity or info.severity
        diag = Diagnostic(code, sev, message, span, help, tuple(notes))
        self.add(diag)
        return diag

    def add(self, diag: Diagnostic) -> None:
        key = (diag.code, diag.span, diag.message)
        if key in self._seen:
            return
        self._seen.add(key)
        self._items.append(diag)

    def extend(self, diags: Iterable[Diagnostic]) -> None:
        for d in diags:
            self.add(d)

    def __iter__(self) -> Iterator[Diagnostic]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self._items if d.severity is Severity.ERROR]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self._items if d.severity is Severity.WARNING]

    @property
    def has_errors(self) -> bool:
        return any(d.severity is Severity.ERROR for d in self._items)

    def sorted(self) -> list[Diagnostic]:
        return sorted(self._items, key=Diagnostic.sort_key)

    def codes(self) -> list[str]:
        return [d.code for d in self._items]


__all__ = ["Severity", "Span", "Diagnostic", "Diagnostics"]
