"""Read the facts of a program's flattened stages that the plan needs, once per program build.

Facts are the comment directives and per-program const directives of its fragment (or compute)
source, the targets each stage samples, and whether the fragment uses derivatives or ``discard``.
Each read is memoised on the flattened source itself (:attr:`FlatSource.facts
<enigma_pack.resolve.flatten.FlatSource.facts>`) together with its diagnostics, which are replayed:
flattened sources are reused across incremental builds (``cache.py``), so facts read from them are too.
"""

from __future__ import annotations

from typing import Callable

from ...core.diagnostics import Diagnostics
from ..directives import program_directives, read_comment_directives, scan_const_directives
from ..flatten import FlatSource
from ..glsl_scan import scan


def fs_memo(fs: FlatSource, name: str, diags: Diagnostics, compute: Callable[[Diagnostics], object]):
    """Memoise a per-source computation on the flattened source, replaying its diagnostics (lint's
    GLSL rules use it too: a stage from the build cache brings their verdict along)."""
    store = fs.facts
    if name in store:
        value, items = store[name]
        diags.extend(items)
        return value
    local = Diagnostics()
    value = compute(local)
    items = list(local)
    diags.extend(items)
    store[name] = (value, items)
    return value


def precompute(fs: FlatSource, stage: str) -> None:
    """Read ahead the facts :class:`ProgramFacts` will read from ``fs`` as stage ``stage`` (done in
    the worker processes of ``parallel.prefetch``; the diagnostics wait in ``fs.facts``)."""
    sink = Diagnostics()
    fs_memo(fs, "scan", sink, lambda d: scan("\n".join(fs.expanded)))
    if stage not in ("fragment", "compute"):
        return
    if stage == "fragment":
        fs_memo(fs, "comment", sink, lambda d: read_comment_directives(fs.lines, d))
    consts = fs_memo(fs, "consts", sink, lambda d: scan_const_directives(fs.lines, fs.expanded))
    fs_memo(fs, "program", sink, lambda d: program_directives(consts, d))


class ProgramFacts:
    """The facts of every program build one plan uses, each read once; diagnostics go to ``diags``."""

    def __init__(self, diags: Diagnostics) -> None:
        self.diags = diags
        # id(program build) -> (the build, kept alive so its id stays unique; its facts)
        self._by_build: dict[int, tuple[object, dict]] = {}

    def of(self, pb) -> dict:
        """Comment directives, per-program const directives and sampled targets of ``pb``."""
        hit = self._by_build.get(id(pb))
        if hit is not None:
            return hit[1]
        facts = self._read(pb)
        self._by_build[id(pb)] = (pb, facts)
        return facts

    def _read(self, pb) -> dict:
        diags = self.diags
        facts: dict = {"samples": set(), "derivatives": False, "discard": False}
        for stage, fs in pb.stages.items():
            g = fs_memo(fs, "scan", diags, lambda d, fs=fs: scan("\n".join(fs.expanded)))
            facts["samples"] |= g.sampled_targets()
            if stage == "fragment":
                facts["derivatives"] = g.uses_derivatives
                facts["discard"] = g.uses_discard
        frag = pb.stages.get("fragment") or pb.stages.get("compute")
        if frag is not None:
            if "fragment" in pb.stages:
                facts["comment"] = fs_memo(
                    frag, "comment", diags, lambda d: read_comment_directives(frag.lines, d)
                )
            else:
                facts["comment"] = None
            consts = fs_memo(
                frag, "consts", diags, lambda d: scan_const_directives(frag.lines, frag.expanded)
            )
            facts["consts"] = consts
            facts["program"] = fs_memo(frag, "program", diags, lambda d: program_directives(consts, d))
        else:
            facts["comment"] = None
            facts["consts"] = []
            facts["program"] = {"mipmap": [], "work_groups": None, "work_groups_render": None}
        return facts
