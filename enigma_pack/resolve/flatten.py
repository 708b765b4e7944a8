"""Flatten one program stage: splice active includes, run our preprocessor, emit GLSL with ``#line``.

The output is what the driver compiles: ``#version`` first, active ``#extension`` lines hoisted after
it (Mesa rejects an ``#extension`` after code), the environment macros the program references, then the
active body. Numeric ``#line N S`` markers keep driver line numbers meaningful — GLSL < 330 numbers the
directive's own line N, ≥ 330 (and ES) the next line — and a source map of segments
``(generated_line, file_id, source_line)`` maps any output line back to pack file:line regardless.

Conditionals span include boundaries, as in Iris, which splices every ``#include`` first and then
preprocesses the whole result once: an included file's ``#endif`` may close an ``#if`` opened in its
includer, and an ``#if`` may open in one file and close in another, so the active lines are the
ones Iris would compile. An ``#include`` on an inactive line is spliced too (its lines start
inactive, but its ``#else``/``#endif`` count), except where the file and everything it includes
balance their own conditionals: there splicing changes nothing and is skipped.

Iris layout packs expand every occurrence of an include. Enigma packs (include-once) keep the same
single conditional stack: a file is spliced at its first include on an active line and later
includes of it add nothing; an include on an inactive line splices the file's conditionals without
counting as that first include.
"""

from __future__ import annotations

import functools
import hashlib
import pickle
import re
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

from ..core.diagnostics import Diagnostics
from ..core.limits import limit, raise_hint
from ..parse.ast import SourceLine
from .cpp import Preprocessor
from .cpp.engine import _MAX_INCLUDE_DEPTH
from .cpp.scan import SourceLines
from .cpp.subtrees import RecordingDiagnostics, StageMemo, SubtreeStore, defined_names
from .dag import bottom_up
from .includes import IncludeGraph, IncludeSite

GENERATED = "<generated>"
#: Whether builds use the include-subtree memo (off only to compare against it: tests, benchmarks).
SUBTREE_MEMO = True
_VERSION_RE = re.compile(r"^\s*#\s*version\s+(\d+)(?:\s+(\w+))?")
_IDENT_RE = re.compile(r"[A-Za-z_]\w*")
_DEFINE_RE = re.compile(r"^\s*#\s*(?:define|undef)\s+([A-Za-z_]\w*)")


@dataclass
class FlatSource:
    text: str
    version: int
    profile: str | None
    files: list[str]
    segments: list[list[int]]  # [generated line, file id, source line]: lists, as the manifest holds them
    lines: list[SourceLine]
    expanded: list[str]
    included: list[str]
    macros: dict = field(default_factory=dict)
    #: Facts later stages read from this source (``plan.facts``): name -> (value, diagnostics). A
    #: cached source carries them into the next build, which replays the diagnostics.
    facts: dict[str, tuple] = field(default_factory=dict, repr=False, compare=False)

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest()

    def source_map(self) -> dict:
        # The rows as they are (made as lists: turning ~1,000 tuples a stage into lists cost a large
        # build ~0.9 s); the outer list is copied.
        return {"files": list(self.files), "segments": list(self.segments)}


def _unpack(self) -> None:
    """Open the stored body (active lines and expanded text) of a source read from the cache."""
    body = self.__dict__.pop("_body", None)
    if body is not None:
        self.__dict__["_packed"], self.__dict__["_expanded"] = pickle.loads(body)


def _get_lines(self) -> list[SourceLine]:
    lines = self.__dict__.get("_lines")
    if lines is None:
        _unpack(self)
        paths, index, numbers, texts = self.__dict__.pop("_packed")
        lines = self.__dict__["_lines"] = [SourceLine(t, paths[i], n) for t, i, n in zip(texts, index, numbers)]
    return lines


def _set_lines(self, lines: list[SourceLine]) -> None:
    _unpack(self)
    self.__dict__["_lines"] = lines
    self.__dict__.pop("_packed", None)


def _get_expanded(self) -> list[str]:
    if "_expanded" not in self.__dict__:
        _unpack(self)
    return self.__dict__["_expanded"]


def _set_expanded(self, expanded: list[str]) -> None:
    _unpack(self)
    self.__dict__["_expanded"] = expanded


def _getstate(self) -> dict:
    state = dict(self.__dict__)
    if "_body" in state:
        return state  # never opened: stored as it was read
    lines = state.pop("_lines", None)
    packed = state.pop("_packed", None)
    if lines is not None:
        ids: dict[str, int] = {}
        index = [ids.setdefault(sl.path, len(ids)) for sl in lines]
        packed = (list(ids), index, [sl.line for sl in lines], [sl.text for sl in lines])
    state["_body"] = pickle.dumps((packed, state.pop("_expanded", None)), protocol=pickle.HIGHEST_PROTOCOL)
    return state


def _setstate(self, state: dict) -> None:
    self.__dict__.update(state)


# `lines` and `expanded` are stored as one nested pickle (the lines as four flat lists) when a
# FlatSource is pickled into the build cache or sent back by a worker, and opened only when read: a
# build served from the cache reads the facts stored with a stage, not its lines, and unpickling
# ~100k small records (or even the strings) would cost more than the preprocessing it saves.
FlatSource.lines = property(_get_lines, _set_lines, doc="The active lines, with their origins.")
FlatSource.expanded = property(_get_expanded, _set_expanded, doc="``lines[i].text`` with every macro expanded.")
FlatSource.__getstate__ = _getstate
FlatSource.__setstate__ = _setstate


def line_directive(version: int, es: bool, next_line: int, file_id: int) -> str:
    """The ``#line`` that makes the *next* line report as ``next_line``.

    Examples:
        >>> line_directive(120, False, 10, 2), line_directive(330, False, 10, 2)
        ('#line 9 2', '#line 10 2')
    """
    if es or version >= 330:
        return f"#line {next_line} {file_id}"
    return f"#line {next_line - 1} {file_id}"


def flatten_stage(
    entry: str,
    graph: IncludeGraph,
    file_lines: Callable[[str], list[str]],
    defines: Mapping[str, str],
    include_once: bool,
    diags: Diagnostics,
    sources: dict[str, SourceLines] | None = None,
    subtrees: SubtreeStore | None = None,
) -> FlatSource | None:
    """Flatten ``entry``; returns None when its include closure has a cycle (already reported).

    ``sources`` (path → loaded lines) may be shared by the stages of one build, so each file is
    loaded and scanned once (``file_lines`` must then give the same lines for a path every time).
    ``subtrees`` (the build's include-subtree memo, :mod:`.cpp.subtrees`, made by
    :func:`subtree_store` with the same ``file_lines``) replays shared headers instead of
    preprocessing them again; Iris layout (not include-once) only. The result is the same.
    """
    if graph.in_cycle(entry):
        return None
    seen: set[str] = {entry}
    ceiling = limit("stage_lines")
    budget = [ceiling]
    included: list[str] = [entry]
    in_included = {entry}

    loaded = sources if sources is not None else {}

    def load(path: str) -> SourceLines:
        out = loaded.get(path)
        if out is None:
            out = loaded[path] = SourceLines(SourceLine(t, path, i) for i, t in enumerate(file_lines(path), start=1))
        budget[0] -= len(out)
        return out

    def site_of(at: SourceLine) -> IncludeSite | None:
        """The resolved include site of a directive line (None: unresolved, reported with the graph)."""
        node = graph.nodes.get(at.path)
        site = node.site_at(at.line) if node is not None else None
        return site if site is not None and site.resolved is not None else None

    def replay_splice(path: str, n: int) -> None:
        if path not in in_included:
            in_included.add(path)
            included.append(path)
        budget[0] -= n

    def splice(site: IncludeSite) -> list[SourceLine] | None:
        resolved = site.resolved
        if resolved not in in_included:
            in_included.add(resolved)
            included.append(resolved)
        if budget[0] <= 0:
            if memo is not None:
                memo.taint()
            return None
        out = load(resolved)
        if memo is not None:
            memo.spliced(resolved, len(out))
        if budget[0] <= 0:
            if memo is not None:
                memo.taint()
            diags.emit(
                "EP205",
                site.span,
                f"Program `{entry}` grows beyond {ceiling} lines while splicing includes",
                help="Add include guards or set `\"include_mode\": \"once\"` in `bundle.json`. "
                     + raise_hint("stage_lines"),
            )
            return None
        return out

    def on_include(target: str, at: SourceLine) -> list[SourceLine] | None:
        site = site_of(at)
        if site is None:
            return None  # reported while building the graph
        if include_once and site.resolved in seen:
            return []
        guard = graph.guard_of(site.resolved)
        if guard is not None and guard in pp.macros:
            # The classic `#ifndef G / #define G … #endif` header whose guard is already defined would
            # splice only inactive lines (and its `//` comments outside the guard): skip it, the
            # multiple-include optimisation of C compilers. The GLSL is the same; only those comment
            # lines are not repeated.
            return []
        seen.add(site.resolved)
        return splice(site)

    def on_skipped_include(target: str, at: SourceLine) -> list[SourceLine] | None:
        # An include on an inactive line: only its conditional directives can matter (Iris splices
        # it all the same), and they matter only when some file it reaches is unbalanced.
        site = site_of(at)
        if site is None or graph.conditionals_balanced(site.resolved):
            return None
        if include_once and site.resolved in seen:
            return None
        return splice(site)

    outer = diags
    memo: StageMemo | None = None
    if subtrees is not None and not include_once:
        memo = StageMemo(subtrees, replay_splice, lambda: budget[0], _MAX_INCLUDE_DEPTH)
        diags = RecordingDiagnostics(memo)  # the callbacks above emit into it too
    pp = Preprocessor(defines, diags, mode="glsl", include=on_include, skipped_include=on_skipped_include, memo=memo)
    result = pp.process(load(entry))
    if memo is not None:
        outer.extend(diags)
        diags = outer

    version, profile = 110, None
    version_line: SourceLine | None = None
    if result.version:
        version_line = result.version[0]
        m = _VERSION_RE.match(version_line.text)
        if m:
            version, profile = int(m.group(1)), m.group(2)
    es = profile == "es"

    files: list[str] = [GENERATED]
    fid: dict[str, int] = {GENERATED: 0}
    out: list[str] = []
    segments: list[list[int]] = []
    state = {"file": None, "line": None}

    def emit(text: str, path: str, line: int, directive_ok: bool = True) -> None:
        if path not in fid:
            fid[path] = len(files)
            files.append(path)
        f = fid[path]
        if state["file"] != f or state["line"] != line - 1:
            if directive_ok:
                out.append(line_directive(version, es, line, f))
            segments.append([len(out) + 1, f, line])
        out.append(text)
        state["file"], state["line"] = f, line

    if version_line is not None:
        emit(version_line.text.strip(), version_line.path, version_line.line, directive_ok=False)
        # Always follow `#version` with a `#line`, so driver logs name our file ids from line 2 on.
        state["file"] = None
    for ext in result.extensions:
        emit(ext.text.strip(), ext.path, ext.line)
    # Environment macros: only the ones the program mentions (model only what the program needs).
    line_texts = {t.text for t in result.lines}
    used: set[str] = set()
    for t in line_texts.union(result.expanded):
        used.update(_identifiers(t))
    in_source = set()
    for t in line_texts:
        m = _DEFINE_RE.match(t)
        if m:
            in_source.add(m.group(1))
    gen = 1
    for name in sorted(defines):
        if name in used and name not in in_source:
            value = defines[name]
            emit(f"#define {name} {value}".rstrip(), GENERATED, gen)
            gen += 1
    # Our preprocessor, like JCPP in Iris, lets a macro be redefined (with a warning); a GLSL driver
    # rejects that, so a redefinition gets a generated `#undef` right before it.
    # An identical redefinition is legal GLSL and left alone.
    defined: dict[str, str] = {n: " ".join(str(defines[n]).split()) for n in defines if n in used and n not in in_source}
    # The loop of `emit`, inlined (it runs once per output line: ~400k lines on a large pack).
    cur_f = -1 if state["file"] is None else state["file"]
    cur_line = -2 if state["line"] is None else state["line"]
    for sl in result.lines:
        text = sl.text
        if "def" in text:  # `#define` and `#undef` (a fast filter before the regex)
            m = _DEFINE_RE.match(text)
            if m:
                name = m.group(1)
                if text.lstrip()[1:].lstrip().startswith("undef"):
                    defined.pop(name, None)
                else:
                    body = " ".join(_strip_line_comment(text[m.end():]).split())
                    if name in defined and defined[name] != body:
                        state["file"], state["line"] = cur_f, cur_line
                        emit(f"#undef {name}", GENERATED, gen)
                        cur_f, cur_line = state["file"], state["line"]
                        gen += 1
                    defined[name] = body
        f = fid.get(sl.path)
        if f is None:
            f = fid[sl.path] = len(files)
            files.append(sl.path)
        line = sl.line
        if f != cur_f or line != cur_line + 1:
            out.append(line_directive(version, es, line, f))
            segments.append([len(out) + 1, f, line])
        out.append(text)
        cur_f, cur_line = f, line
    text = "\n".join(out) + "\n"
    return FlatSource(
        text=text,
        version=version,
        profile=profile,
        files=files,
        segments=segments,
        lines=list(result.lines),
        expanded=list(result.expanded),
        included=included,
    )


def subtree_store(graph: IncludeGraph, file_lines: Callable[[str], list[str]],
                  macro_names: Iterable[str], kept: dict | None = None, edits: object = None) -> SubtreeStore:
    """The include-subtree memo of one build over ``graph`` (see :mod:`.cpp.subtrees`).

    ``macro_names`` are the names the stages' defines can hold (environment, options, stage macros);
    with every name a ``#define`` in a graph file can define they are the names whose state an entry
    depends on. ``kept`` (a dict that outlives builds: ``watch``'s cache) keeps the entries across
    builds; they are filed under their closure's content, and ``kept`` holds those of one set of
    names and option ``edits`` (what ``file_lines`` applies) at a time.
    """
    texts: dict[str, str] = {}

    def file_text(path: str) -> str | None:
        if path not in graph.nodes:
            return ""  # never spliced (reported with the graph)
        if path not in texts:
            texts[path] = "\n".join(file_lines(path))
        return texts[path]

    def eligible(path: str) -> bool:
        node = graph.nodes.get(path)
        return node is None or node.balanced()

    heights: dict[str, int] = {}

    def children(path: str):
        return graph.graph.successors(path) if path in graph.graph else ()

    def height(path: str) -> int:
        """The longest include chain below ``path`` (a cycle reads as too deep)."""
        return bottom_up(path, children, lambda p, below: 1 + max(below, default=0), heights,
                         missing=_MAX_INCLUDE_DEPTH)

    names = set(macro_names)
    for node in graph.nodes.values():
        names.update(defined_names(node.lines))

    def version(path: str) -> str:
        h = hashlib.sha1()
        for p in sorted(graph.closure(path)):
            node = graph.nodes.get(p)
            h.update(f"{p}\0{node.sha256 if node is not None else '-'}\0".encode("utf-8", "surrogateescape"))
        return h.hexdigest()

    entries = None
    if kept is not None:
        signature = (frozenset(names), edits)
        if kept.get("signature") != signature or sum(map(len, kept.get("entries", {}).values())) > _KEPT_ENTRIES:
            kept.clear()
            kept.update(signature=signature, entries={})
        entries = kept["entries"]
    return SubtreeStore(children, file_text, eligible, height, names, version, entries)


#: Entries ``watch`` keeps across builds before it starts again (~1 KiB to ~1 MiB each).
_KEPT_ENTRIES = 20_000


@functools.lru_cache(maxsize=65536)
def _identifiers(text: str) -> frozenset[str]:
    return frozenset(_IDENT_RE.findall(text))


def _strip_line_comment(text: str) -> str:
    i = text.find("//")
    j = text.find("/*")
    cut = [k for k in (i, j) if k >= 0]
    return text[: min(cut)] if cut else text

