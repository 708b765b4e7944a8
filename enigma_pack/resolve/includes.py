"""Resolve ``#include`` lines into a networkx DAG of pack files; report missing files, cycles, escapes.

Detection is textual, as in Iris: a line whose trimmed text starts with ``#include`` is an include even
inside an inactive ``#if`` branch or a block comment, so the graph (and change invalidation) is a
superset of what any one option combination uses. Flattening (``flatten.py``) splices active
includes, and inactive ones only where the file's conditionals reach outside it
(:meth:`IncludeGraph.conditionals_balanced`). networkx stays inside this module: callers get plain
types.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field
from typing import Callable, Iterable

import networkx as nx

from ..core.diagnostics import Diagnostics, Span
from ..core.lines import split_lines
from ..pack import PackPathError, normalize
from .cpp import conditionals_balanced
from .dag import bottom_up

ROOT = "shaders"
ENGINE_PREFIX = "engine:"

_INCLUDE_RE = re.compile(r"^\s*#\s*include\b(?P<rest>.*)$")
_HOST_ABS_RE = re.compile(r"^(?:[A-Za-z]:[\\/]|\\\\|~[\\/]|file:)")
# The flattened size of one program is bounded (`stage_lines` of enigma_pack.core.limits), so a header
# included everywhere without a guard in every-occurrence mode cannot grow exponentially.


@dataclass(frozen=True, slots=True)
class IncludeSite:
    """One ``#include`` line: where it is, what it names, what it resolved to (None if unresolved)."""

    path: str
    line: int
    column: int
    end_column: int
    target: str
    quoted: str  # '"' | '<' | '' — the delimiter used
    trailing: str  # text after the closing delimiter (a trailing comment, usually a mistake)
    resolved: str | None

    @property
    def span(self) -> Span:
        return Span(self.path, self.line, self.column, self.line, self.end_column)


def parse_include_line(text: str) -> tuple[str, str, str, int, int] | None:
    """Split an ``#include`` line into (target, delimiter, trailing text, start col, end col).

    Examples:
        >>> parse_include_line('#include "/lib/a.glsl" // x')[:3]
        ('/lib/a.glsl', '"', '// x')
        >>> parse_include_line("  #include lib/b.glsl")[:2]
        ('lib/b.glsl', '')
    """
    m = _INCLUDE_RE.match(text)
    if not m:
        return None
    start_col = len(text) - len(text.lstrip()) + 1
    rest = m.group("rest").strip()
    delim = ""
    trailing = ""
    if rest.startswith('"'):
        delim = '"'
        close = rest.find('"', 1)
        if close == -1:
            target = rest[1:]
        else:
            target, trailing = rest[1:close], rest[close + 1 :].strip()
    elif rest.startswith("<"):
        delim = "<"
        close = rest.find(">", 1)
        if close == -1:
            target = rest[1:]
        else:
            target, trailing = rest[1:close], rest[close + 1 :].strip()
    else:
        target = rest
    return target.strip(), delim, trailing, start_col, len(text.rstrip()) + 1


def resolve_target(includer: str, target: str) -> str:
    """Pack path of an include target; ``/`` is the pack's ``shaders/`` root (Iris), else relative.

    Raises :class:`PackPathError` when the path leaves ``shaders/`` or is a host-absolute path.

    Examples:
        >>> resolve_target("shaders/program/composite.fsh", "/lib/common.glsl")
        'shaders/lib/common.glsl'
        >>> resolve_target("shaders/program/composite.fsh", "../lib/common.glsl")
        'shaders/lib/common.glsl'
    """
    if _HOST_ABS_RE.match(target):
        raise PackPathError(target, "absolute")
    engine = includer.startswith(ENGINE_PREFIX)
    base_path = includer[len(ENGINE_PREFIX):] if engine else includer
    if target.startswith("/"):
        out = normalize(target.lstrip("/"), ROOT)
    else:
        out = normalize(target, base_path.rsplit("/", 1)[0])
    if not (out == ROOT or out.startswith(ROOT + "/")):
        raise PackPathError(target, "parent")
    return ENGINE_PREFIX + out if engine else out


_GUARD_OPEN_RE = re.compile(r"^\s*#\s*ifndef\s+([A-Za-z_]\w*)\s*(?://.*)?$")
_GUARD_DEFINE_RE = re.compile(r"^\s*#\s*define\s+([A-Za-z_]\w*)\b")
_COND_RE = re.compile(r"^\s*#\s*(if|ifdef|ifndef|endif)\b")


@dataclass
class FileNode:
    path: str
    lines: list[str]
    sha256: str
    includes: list[IncludeSite] = field(default_factory=list)
    _sites: dict[int, IncludeSite] | None = None
    _guard: str | None | bool = False  # False: not computed yet
    _balanced: bool | None = None  # None: not computed yet

    def site_at(self, line: int) -> IncludeSite | None:
        if self._sites is None:
            self._sites = {s.line: s for s in self.includes}
        return self._sites.get(line)

    def balanced(self) -> bool:
        """Whether this file's own conditional directives close exactly what they open."""
        if self._balanced is None:
            self._balanced = conditionals_balanced(self.lines)
        return self._balanced

    def guard(self) -> str | None:
        """The include-guard macro when the whole file is ``#ifndef G / #define G … #endif``.

        Only blank lines and ``//`` comments may stand outside the guard; a block comment or any code
        outside it means no guard (conservative: a wrong "no" only costs time).
        """
        if self._guard is not False:
            return self._guard  # type: ignore[return-value]
        self._guard = None
        body = [(i, t) for i, t in enumerate(self.lines) if t.strip() and not t.strip().startswith("//")]
        if len(body) < 3:
            return None
        m = _GUARD_OPEN_RE.match(body[0][1])
        d = _GUARD_DEFINE_RE.match(body[1][1])
        if not m or not d or m.group(1) != d.group(1):
            return None
        if "/*" in "".join(t for _, t in body[:2]):
            return None
        depth = 0
        for k, (_, t) in enumerate(body):
            c = _COND_RE.match(t)
            if not c:
                continue
            depth += -1 if c.group(1) == "endif" else 1
            if depth == 0 and k != len(body) - 1:
                return None  # the guard closes before the end of the file
        if depth != 0 or not _COND_RE.match(body[-1][1]):
            return None
        self._guard = m.group(1)
        return self._guard


class IncludeGraph:
    """The include DAG over pack files (and engine-pack files, prefixed ``engine:``)."""

    def __init__(self) -> None:
        self.graph = nx.DiGraph()
        self.nodes: dict[str, FileNode] = {}
        self.cycles: list[list[str]] = []
        self._balanced: dict[str, bool] = {}
        self._closures: dict[str, frozenset[str]] = {}

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def build(
        cls,
        starts: Iterable[str],
        read: Callable[[str], str | None],
        exists: Callable[[str], bool],
        diags: Diagnostics,
        *,
        case_match: Callable[[str], str | None] | None = None,
        escaped: Callable[[str], bool] | None = None,
        kind: Callable[[str], str | None] | None = None,
    ) -> "IncludeGraph":
        """Breadth-first from the start files. ``read(path)`` returns text or None (already reported).

        A target missing from the pack is looked up in the engine pack under the same path
        (``engine:shaders/…``) before it is reported: the engine library is the last fallback layer.
        """
        g = cls()

        def chain(path: str) -> list[str]:
            """`included from` notes: one path back from ``path`` to a program file."""
            notes, seen_chain, cur = [], {path}, path
            while True:
                preds = sorted(g.graph.predecessors(cur)) if cur in g.graph else []
                if not preds or preds[0] in seen_chain:
                    return notes
                site = g.graph.edges[preds[0], cur]["sites"][0]
                notes.append(f"`{cur}` is included from `{preds[0]}:{site.line}`")
                seen_chain.add(preds[0])
                cur = preds[0]

        queue = list(dict.fromkeys(starts))
        seen = set(queue)
        while queue:
            path = queue.pop(0)
            text = read(path)
            if text is None:
                continue
            lines = split_lines(text)
            node = FileNode(path, lines, hashlib.sha256(text.encode("utf-8", "replace")).hexdigest())
            g.nodes[path] = node
            g.graph.add_node(path)
            for i, line in enumerate(lines, start=1):
                if "include" not in line:
                    continue
                parsed = parse_include_line(line)
                if parsed is None:
                    continue
                target, delim, trailing, col, end_col = parsed
                site_span = Span(path, i, col, i, end_col)
                resolved: str | None = None
                if not target:
                    diags.emit("EP204", site_span, "`#include` names no file")
                else:
                    try:
                        candidate = resolve_target(path, target)
                    except PackPathError as exc:
                        what = {"absolute": "is a host-absolute path", "parent": "climbs above the pack's `shaders/` root"}.get(
                            exc.reason, "leaves the pack root"
                        )
                        diags.emit(
                            "EP203",
                            site_span,
                            f"Include `{target}` {what}",
                            help="Include files inside the pack; `/` means the pack's `shaders/` folder",
                            notes=chain(path),
                        )
                        candidate = None
                    if candidate is not None and escaped is not None and escaped(candidate):
                        diags.emit(
                            "EP203",
                            site_span,
                            f"Include `{target}` resolves through a symlink to a file outside the pack",
                            help="Copy the file into the pack instead of linking to it",
                        )
                        candidate = None
                    if candidate is not None:
                        if exists(candidate):
                            resolved = candidate
                        elif not candidate.startswith(ENGINE_PREFIX) and exists(ENGINE_PREFIX + candidate):
                            resolved = ENGINE_PREFIX + candidate
                        elif kind is not None and (what := kind(candidate)) is not None:
                            # There is something at the path, but nothing a file can be read from.
                            diags.emit(
                                "EP201",
                                site_span,
                                f"Included file `{target}` is {what}, not a file (`{candidate}`)",
                                help="Include a regular file; replace the entry with the file it should be",
                                notes=chain(path),
                            )
                        else:
                            help_text = None
                            alt = case_match(candidate) if case_match else None
                            if alt:
                                help_text = f"Did you mean `{alt}`? File names are case-sensitive"
                            diags.emit(
                                "EP201",
                                site_span,
                                f"Included file `{target}` does not exist (looked for `{candidate}`)",
                                help=help_text or "Check the path; `/` means the pack's `shaders/` folder",
                                notes=chain(path),
                            )
                site = IncludeSite(path, i, col, end_col, target, delim, trailing, resolved)
                node.includes.append(site)
                if resolved is not None:
                    if g.graph.has_edge(path, resolved):
                        g.graph.edges[path, resolved]["sites"].append(site)
                    else:
                        g.graph.add_edge(path, resolved, sites=[site])
                    if resolved not in seen:
                        seen.add(resolved)
                        queue.append(resolved)
        g._report_cycles(diags)
        return g

    def _report_cycles(self, diags: Diagnostics) -> None:
        reported: set[frozenset] = set()
        for cycle in nx.simple_cycles(self.graph):
            key = frozenset(cycle)
            if key in reported:
                continue
            reported.add(key)
            # Rotate so the cycle starts at its smallest path: stable messages.
            k = cycle.index(min(cycle))
            cycle = cycle[k:] + cycle[:k]
            self.cycles.append(cycle)
            closing = self.graph.edges[cycle[-1], cycle[0]]["sites"][0]
            chain = " -> ".join(f"`{p}`" for p in cycle + [cycle[0]])
            notes = []
            for a, b in zip(cycle, cycle[1:] + cycle[:1]):
                s = self.graph.edges[a, b]["sites"][0]
                notes.append(f"`{a}:{s.line}` includes `{b}`")
            diags.emit(
                "EP202",
                closing.span,
                f"Include cycle {chain}",
                notes=notes,
                help="Remove one of the includes; include guards do not help because includes resolve first",
            )
            if len(self.cycles) >= 50:
                break

    # -- queries ------------------------------------------------------------------------------
    def guard_of(self, path: str) -> str | None:
        node = self.nodes.get(path)
        return node.guard() if node is not None else None

    def conditionals_balanced(self, path: str) -> bool:
        """Whether ``path`` and every file it reaches balance their own conditionals.

        Such a file spliced on an inactive line changes nothing (all its lines stay inactive and the
        stack of open conditionals is the same after it), so the flattener need not splice it there.
        A file missing from the graph counts as balanced: it cannot be spliced anyway.
        """
        if path not in self._balanced:
            self._balanced[path] = all(
                self.nodes[p].balanced() for p in self.closure(path) if p in self.nodes
            )
        return self._balanced[path]

    def closure(self, path: str) -> set[str]:
        """Every file reachable from ``path`` (including itself)."""
        closure = self._closures.get(path)
        if closure is None:
            closure = self._closure(path)
        return set(closure)

    def _closure(self, path: str) -> frozenset[str]:
        """Made bottom-up from the closures of the files ``path`` includes (each once per graph: a
        breadth-first walk per file cost a deep pack ~0.3 s); where the graph has a cycle, by a walk."""
        closures = self._closures
        if path not in self.graph:
            closures[path] = frozenset((path,))
        elif self.cycles:
            closures[path] = frozenset({path} | nx.descendants(self.graph, path))
        else:
            bottom_up(path, self.graph.successors, lambda p, below: frozenset((p,)).union(*below), closures)
        return closures[path]

    def in_cycle(self, path: str) -> bool:
        closure = self.closure(path)
        return any(set(c) & closure for c in self.cycles)

    def dependants(self, changed: Iterable[str]) -> set[str]:
        """Every file whose flattened text may change when ``changed`` files change."""
        out: set[str] = set()
        for c in changed:
            if c in self.graph:
                out.add(c)
                out |= nx.ancestors(self.graph, c)
        return out

    def edges(self) -> list[tuple[str, str, int]]:
        """(includer, included, first include line) for every edge, sorted."""
        out = []
        for a, b, data in self.graph.edges(data=True):
            out.append((a, b, data["sites"][0].line))
        return sorted(out)

    def to_dot(self) -> str:
        lines = ["digraph includes {", "  rankdir=LR;", '  node [shape=box, fontname="monospace"];']
        for n in sorted(self.graph.nodes):
            lines.append(f'  "{n}";')
        for a, b, line in self.edges():
            lines.append(f'  "{a}" -> "{b}" [label="{line}"];')
        lines.append("}")
        return "\n".join(lines) + "\n"
