"""Include-subtree memoisation: preprocess a shared header once per macro state, replay it after.

A large pack's stages include the same headers again and again, and most of a stage's
preprocessing is the same header subtree processed under the same macros. Processing an included
file ``F`` (and everything it includes) is a pure function of a small part of the state it starts
in, so its effects are recorded once and replayed wherever that part of the state is the same. The
output is identical, line for line and diagnostic for diagnostic (``tests/test_subtrees.py``
compares every stage of every test pack with the memo and without).

**What an entry depends on** (checked before a replay):

- the macros the subtree can read: every name in ``M`` (every name that is ever ``#define``\\ d in
  the pack, plus the environment and stage macros — no other name can be defined at any point of a
  build) that appears in some file of ``F``'s include closure, plus, transitively, the names in the
  bodies of those macros as defined at entry (an outer macro's expansion reads them). Their
  definitions at entry must be equal — name, parameters, body and origin;
- ``__VERSION__`` (the active ``#version``);
- enough token budget: expansion budgets depend on the run's remaining budget, so an entry keeps
  the least entry budget under which no line's budget was clipped (``need``) and what it spent;
- enough of the stage's line budget (``EP205``) and of the include depth (``EP132``).

**When a subtree is not memoised** (processed as without the memo): its closure has unbalanced
conditionals (its ``#endif`` may close an includer's ``#if``), a cycle, or ``##`` (pasting makes
names that are not in the text); include-once mode (the set of files already seen is state);
and, found while recording, a ``#version`` (it is state later lines read), or an expansion that hit
a bound (``EP133``: the poisoned-macro set is state).

**What an entry replays**, in order: output lines with their expanded text, hoisted ``#extension``
lines, every diagnostic *emitted* (replayed through the collector, so its de-duplication runs against
the new context), every splice (the flattener's ``included`` order and line budget), every macro
definition and removal (in order, so the macro table's order is the same), and nested entries.

Entries live in a :class:`SubtreeStore` per build (shared by the stages of one process, like the
file scans); :class:`StageMemo` is one stage's use of it.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Iterable

from ...core.diagnostics import Diagnostic, Diagnostics
from ..dag import bottom_up

if TYPE_CHECKING:
    from .engine import Preprocessor

__all__ = ["SubtreeStore", "StageMemo", "RecordingDiagnostics", "MAX_CANDIDATES"]

_IDENT_RE = re.compile(r"[A-Za-z_]\w*")
_DEFINED_NAME_RE = re.compile(r"#\s*define\s+([A-Za-z_]\w*)")
#: Entries kept per file (the most recently used first): states beyond these are recorded anew.
MAX_CANDIDATES = 8
_NONE = -(1 << 62)

# Event kinds.
_OUT, _EXT, _DIAG, _SPLICE, _DEF, _CHILD = range(6)


@functools.lru_cache(maxsize=16384)
def _body_names(body: str) -> frozenset[str]:
    return frozenset(_IDENT_RE.findall(body))


def defined_names(texts: Iterable[str]) -> set[str]:
    """Every name a ``#define`` in ``texts`` can define (commented-out ones too: an option edit may
    turn them on)."""
    out: set[str] = set()
    for text in texts:
        if "define" in text:
            out.update(_DEFINED_NAME_RE.findall(text))
    return out


@dataclass(slots=True)
class Entry:
    """One recorded subtree: what it read at entry, what it needs, and its effects."""

    names: tuple[str, ...]
    values: tuple
    version: str | None
    need: int  # the least run token budget at entry under which no line's budget was clipped
    spent: int  # run token budget spent
    lines: int  # stage line budget spent (lines spliced)
    events: list = field(default_factory=list)


@dataclass(slots=True)
class _Rec:
    """An entry being recorded."""

    entry: Entry
    lo: int  # output cursor (lines and expanded)
    xo: int  # hoisted-extension cursor
    budget0: int
    demand_saved: int
    poisoned0: int
    tainted: bool = False


class SubtreeStore:
    """The entries of one build, with the static facts about each file they need.

    Args:
        children: ``path`` → the files it includes directly.
        file_text: ``path`` → the text the preprocessor will read (options applied), or None.
        eligible_file: ``path`` → whether its own conditionals balance and it takes part (no cycle).
        height: ``path`` → the longest include chain below it.
        names: ``M``, every macro name that can be defined in this build.
        version: ``path`` → a digest of the content of its closure: entries are filed under it, so
            ``entries`` may outlive the build (``watch`` keeps them) and an edited file's includers
            never find the entries made before the edit.
        entries: Where entries are kept (a dict that outlives the build, or a new one).
    """

    def __init__(self, children: Callable[[str], Iterable[str]], file_text: Callable[[str], str | None],
                 eligible_file: Callable[[str], bool], height: Callable[[str], int], names: Iterable[str],
                 version: Callable[[str], str] | None = None, entries: dict | None = None) -> None:
        self._children = children
        self._file_text = file_text
        self._eligible_file = eligible_file
        self.height = height
        self.names = frozenset(names)
        self._version = version
        self.entries: dict[tuple, list[Entry]] = {} if entries is None else entries
        self._keys: dict[str, tuple] = {}
        self._own: dict[str, frozenset[str] | None] = {}
        self._reach: dict[str, frozenset[str] | None] = {}
        self.hits = 0
        self.misses = 0

    def key(self, path: str) -> tuple:
        """What ``path``'s entries are filed under: the path and its closure's content."""
        key = self._keys.get(path)
        if key is None:
            key = self._keys[path] = (path, self._version(path) if self._version is not None else "")
        return key

    def _own_names(self, path: str) -> frozenset[str] | None:
        if path not in self._own:
            text = self._file_text(path)
            # A name a `#define` here could define that is not in M (it cannot be, unless the
            # text differs from what M was read from): not memoised, to be safe.
            ok = (text is not None and "##" not in text and self._eligible_file(path)
                  and defined_names(text.split("\n")) <= self.names)
            self._own[path] = frozenset(_IDENT_RE.findall(text)).intersection(self.names) if ok else None
        return self._own[path]

    def reach(self, path: str) -> frozenset[str] | None:
        """The names of ``M`` in ``path``'s include closure; None when it is not memoised (a file
        below it is not; a cycle counts as one that is not)."""

        def combine(p: str, below: list) -> frozenset[str] | None:
            own = self._own_names(p)
            return None if own is None or None in below else own.union(*below)

        return bottom_up(path, self._children, combine, self._reach, missing=None)

    def add(self, path: str, entry: Entry) -> None:
        found = self.entries.setdefault(self.key(path), [])
        found.insert(0, entry)
        del found[MAX_CANDIDATES:]


class RecordingDiagnostics(Diagnostics):
    """A stage's collector: every diagnostic emitted is also an event of the entry being recorded
    (before de-duplication, which a replay runs again in its own context)."""

    def __init__(self, memo: StageMemo) -> None:
        super().__init__()
        self._memo = memo

    def add(self, diag: Diagnostic) -> None:
        memo = self._memo
        if memo.recs and not memo.replaying:
            memo.recs[-1].entry.events.append((_DIAG, diag))
        super().add(diag)


class StageMemo:
    """One stage's use of a :class:`SubtreeStore`.

    The flattener reports its splices (:meth:`spliced`) and replays them through ``on_splice``;
    ``lines_left`` is its remaining line budget.
    """

    def __init__(self, store: SubtreeStore, on_splice: Callable[[str, int], None], lines_left: Callable[[], int],
                 max_depth: int) -> None:
        self.store = store
        self.on_splice = on_splice
        self.lines_left = lines_left
        self.max_depth = max_depth
        self.recs: list[_Rec] = []
        self.replaying = 0

    # ------------------------------------------------------------------------ hooks while recording

    def spliced(self, path: str, lines: int) -> None:
        if self.recs and not self.replaying:
            rec = self.recs[-1]
            rec.entry.events.append((_SPLICE, path, lines))
            rec.entry.lines += lines

    def defined(self, name: str, macro) -> None:
        if self.recs and not self.replaying:
            self.recs[-1].entry.events.append((_DEF, name, macro))

    def taint(self) -> None:
        """Something the entries being recorded cannot capture happened: none of them is kept."""
        for rec in self.recs:
            rec.tainted = True

    # ----------------------------------------------------------------------------------- the run

    def run(self, pp: Preprocessor, lines, depth: int) -> None:
        """Process an included file's ``lines`` at ``depth``: replayed, recorded or as is."""
        path = lines[0].path if lines else None
        store = self.store
        table = pp._table
        reach = store.reach(path) if path is not None else None
        if reach is None or depth + store.height(path) >= self.max_depth:
            pp._process(lines, depth)
            return
        if table._poisoned or table._run_exhausted:
            self.taint()
            pp._process(lines, depth)
            return
        macros = table.macros
        budget = table._run_budget
        found = store.entries.get(store.key(path))
        if found:
            for i, entry in enumerate(found):
                if (entry.version == table.version and budget >= entry.need
                        and self.lines_left() - entry.lines > 0 and _same(macros, entry.names, entry.values)):
                    if i:
                        found.insert(0, found.pop(i))
                    store.hits += 1
                    self._replay(pp, entry)
                    return
        store.misses += 1
        self._record(pp, lines, depth, path, reach)

    def _flush(self, pp: Preprocessor) -> None:
        """Close the current entry's pending output into an event."""
        if not self.recs:
            return
        rec = self.recs[-1]
        out, exp, ext = pp._out_lines, pp._out_expanded, pp._out_extensions
        if len(out) > rec.lo:
            rec.entry.events.append((_OUT, out[rec.lo:], exp[rec.lo:]))
            rec.lo = len(out)
        if len(ext) > rec.xo:
            rec.entry.events.append((_EXT, ext[rec.xo:]))
            rec.xo = len(ext)

    def _resume(self, pp: Preprocessor, child: Entry) -> None:
        """The includer's entry after a nested one: the nested entry as one event, cursors past it."""
        if not self.recs:
            return
        rec = self.recs[-1]
        rec.entry.events.append((_CHILD, child))
        rec.entry.lines += child.lines
        rec.lo = len(pp._out_lines)
        rec.xo = len(pp._out_extensions)

    def _record(self, pp: Preprocessor, lines, depth: int, path: str, reach: frozenset[str]) -> None:
        table = pp._table
        macros = table.macros
        names = set(reach)
        todo = [n for n in reach if n in macros]
        tainted = False
        while todo:
            body = macros[todo.pop()].body
            if "##" in body:
                tainted = True
            for n in _body_names(body):
                if n not in names and n in self.store.names:
                    names.add(n)
                    if n in macros:
                        todo.append(n)
        ordered = tuple(names)
        entry = Entry(ordered, tuple(macros.get(n) for n in ordered), table.version, 0, 0, 0)
        self._flush(pp)
        rec = _Rec(entry, len(pp._out_lines), len(pp._out_extensions), table._run_budget, table.demand,
                   len(table._poisoned), tainted)
        table.demand = _NONE
        self.recs.append(rec)
        try:
            pp._process(lines, depth)
            self._flush(pp)
        finally:
            self.recs.pop()
            demand = table.demand
            table.demand = max(rec.demand_saved, demand)
        entry.need = rec.budget0 + demand if demand != _NONE else _NONE
        entry.spent = rec.budget0 - table._run_budget
        # A clipped line budget (demand > 0) depends on how much of the run was spent before.
        if len(table._poisoned) != rec.poisoned0 or table._run_exhausted or demand > 0:
            rec.tainted = True
        if rec.tainted:
            self.taint()
            if self.recs:  # the includer's entry is tainted too; keep its cursors honest
                self.recs[-1].lo = len(pp._out_lines)
                self.recs[-1].xo = len(pp._out_extensions)
            return
        self.store.add(path, entry)
        self._resume(pp, entry)

    def _replay(self, pp: Preprocessor, entry: Entry) -> None:
        table = pp._table
        self._flush(pp)
        before = table._run_budget
        if entry.need != _NONE:
            table.demand = max(table.demand, entry.need - before)
        self.replaying += 1
        try:
            self._apply(pp, entry)
        finally:
            self.replaying -= 1
        table._run_budget = before - entry.spent
        self._resume(pp, entry)

    def _apply(self, pp: Preprocessor, entry: Entry) -> None:
        out, exp, ext = pp._out_lines, pp._out_expanded, pp._out_extensions
        macros = pp._table.macros
        diags = pp.diags
        for ev in entry.events:
            kind = ev[0]
            if kind == _OUT:
                out.extend(ev[1])
                exp.extend(ev[2])
            elif kind == _CHILD:
                self._apply(pp, ev[1])
            elif kind == _DEF:
                if ev[2] is None:
                    macros.pop(ev[1], None)
                else:
                    macros[ev[1]] = ev[2]
            elif kind == _SPLICE:
                self.on_splice(ev[1], ev[2])
            elif kind == _DIAG:
                diags.add(ev[1])
            else:
                ext.extend(ev[1])


def _same(macros: dict, names: tuple[str, ...], values: tuple) -> bool:
    get = macros.get
    for n, v in zip(names, values):
        now = get(n)
        if now is not v and now != v:
            return False
    return True
