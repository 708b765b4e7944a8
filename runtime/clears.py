"""Which per-frame clears a pipeline can skip: a target every pixel of which a pass writes before
anything reads it needs no clear.

Iris clears every buffer whose ``clear`` is set, both sides, at the start of each frame; on an
H100 that was 3.5–4.8 ms of a 11–16 ms EnigmaDefault frame at 1080p, more than the lighting. The
clear is dead work for a buffer a fullscreen pass overwrites before any pass reads it (a bloom
atlas, a composite scratch buffer). :func:`plan_clears` decides that once per pipeline, from the
manifest and the compiled programs, by walking the frame's passes in order and following each
side of each colour target the way the runtime resolves it (``reads`` entries, else the side
written last, as :func:`enigma_runtime.binding.read_side`):

* a side starts the frame *stale* (it would have been cleared);
* a pass that reads a stale side (a sampler, a mip-chain generation, a copy source, an image
  unit, blending onto it, or the frame's presentation of ``colortex0``) needs the clear;
* a write that may leave pixels untouched (a geometry draw, a blended or scaled fullscreen draw,
  a fragment shader with ``discard`` or an output it may not write, a vertex shader that is not a
  plain fullscreen pass-through, a compute program's image stores) onto a stale side needs it too;
* a write that covers every pixel — what :func:`enigma_runtime.lowering.explain_lowering`
  accepts for that draw buffer: one fullscreen triangle, pass-through vertex shader, no
  ``discard``, no blending, the output declared and stored at every pixel — makes the side fresh.

A side never read stale skips its clear; everything else is cleared as before. Depth targets follow
the same rule — a geometry pass depth-tests against its depth attachment (a read), a depth snapshot
through ``glCopyImageSubData`` overwrites its target whole (``depthtex1``, ``shadowtex1``).
Integer targets, and every target while observers watch the frame (target dumps, NaN watch: they
read sides between passes), are always cleared. The test suite renders every fixture
pack and EnigmaDefault with and without the skips and compares every pixel.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from enigma_pack.core.store import Store, cache_disabled, digest
from enigma_pack.core.vocabulary import image_target

from .binding import target_for
from .context import ImageCopy
from .glsl_text import code_view
from .lowering import _OUT_COLOR_NAME, _layout_key, _pass_layouts, explain_lowering
from .meshcache import runtime_fingerprint
from .programs import read_stage

__all__ = ["COVERAGE_CACHE_VERSION", "ClearPlan", "covered_slots", "plan_clears"]


@dataclass(slots=True)
class ClearPlan:
    """The clears one pipeline skips.

    Attributes:
        skipped: ``(target, side)`` pairs whose per-frame clear is skipped; a side the target
            does not have (``side_of`` maps it to ``main``) is listed as ``alt`` all the same.
        kept: ``(target, side)`` -> why that side is still cleared (a sentence fragment).
    """

    skipped: frozenset[tuple[str, str]] = frozenset()
    kept: dict[tuple[str, str], str] = field(default_factory=dict)


#: Bumped when what :func:`covered_slots` stores changes (the runtime fingerprint covers code edits).
COVERAGE_CACHE_VERSION = "1"


def covered_slots(fragment: str, vertex: str, layouts) -> tuple[bool, ...]:
    """Per draw-buffer slot, whether a fullscreen draw of these stages writes every pixel of it.

    The answer needs the lowering's whole analysis of the fragment stage (~20 ms a program on the
    2-core VM, 0.1 s of EnigmaDefault's preview), and depends on nothing but the two texts and the
    attachments' layouts, so it is kept on disk (``coverage`` namespace of
    :class:`enigma_pack.core.store.Store`, keyed by those and the runtime's files).
    """
    store = None if cache_disabled() else Store("coverage", COVERAGE_CACHE_VERSION)
    key = digest("coverage", COVERAGE_CACHE_VERSION, runtime_fingerprint(), fragment, vertex,
                 repr([_layout_key(lay) for lay in layouts]))
    if store is not None:
        hit = store.get_object(key, tuple)
        if hit is not None:
            return hit
    result = explain_lowering(fragment, vertex, layouts)
    slots: tuple[bool, ...] = ()
    if result.source:
        written = _unconditional_outputs(fragment)
        slots = tuple(image is not None and loc in written for loc, image in enumerate(result.outputs))
    if store is not None and store.put_object(key, slots):
        store.evict()
    return slots


def plan_clears(pipe) -> ClearPlan:
    """The :class:`ClearPlan` of a pipeline whose programs compiled (``Pipeline.from_manifest``)."""
    specs = pipe.targets.specs
    kept: dict[str, str] = {}
    candidates = set()
    exact_copies = ImageCopy().available
    for name, spec in specs.items():
        if not spec.clear or spec.kind == "noisetex":
            continue
        if spec.layout.integer:
            for s in ("main", "alt"):
                kept[(name, s)] = "integer targets are always cleared"
            continue
        candidates.add(name)
    stale = {(n, s) for n in candidates for s in ("main", "alt")}
    latest: dict[str, str] = {}
    coverage: dict[tuple, tuple] = {}

    def side(name: str, asked: str | None) -> str:
        return pipe.targets.side_of(name, asked)

    def keep(key: tuple[str, str], why: str) -> None:
        # A side that must be cleared is, from here on, as good as fresh.
        stale.discard(key)
        kept.setdefault(key, why)

    def read(name: str | None, asked: str | None, why: str) -> None:
        if name in candidates and (name, side(name, asked)) in stale:
            keep((name, side(name, asked)), why)

    def write(name: str, asked: str | None, full: bool, why: str) -> None:
        if name not in candidates:
            return
        key = (name, side(name, asked))
        if full:
            stale.discard(key)
        elif key in stale:
            keep(key, why)

    def full_slots(index: int, spec: dict) -> tuple:
        """Per draw-buffer slot, whether the fullscreen pass writes every pixel of it."""
        key = str(spec.get("program", ""))
        record = (pipe.manifest.get("programs") or {}).get(key) or {}
        stages = record.get("stages") or {}
        layouts, size, _dropped = _pass_layouts(pipe, spec)
        blends = [a.get("blend", "off") for a in sorted(spec.get("attachments") or [], key=lambda a: a.get("slot", 0))]
        if spec.get("scale") or spec.get("blend", "off") != "off" or size is None or set(stages) != {"vertex", "fragment"}:
            return tuple(False for _ in layouts)
        memo = (key, tuple(id(lay) for lay in layouts))
        if memo not in coverage:
            try:
                texts = {s: read_stage(pipe.root, stages[s]) for s in ("vertex", "fragment")}
                slots = covered_slots(texts["fragment"], texts["vertex"], layouts)
            except (OSError, ValueError):
                slots = ()
            coverage[memo] = slots
        slots = coverage[memo]
        return tuple(i < len(slots) and slots[i] and blends[i] == "off" for i in range(len(layouts)))

    for index, spec in enumerate(pipe.passes):
        kind = spec.get("kind")
        pid = spec.get("id", "")
        if kind in ("geometry", "fullscreen", "compute"):
            cp = pipe.programs.get(spec.get("program", ""))
            if cp is None:
                continue
            for name in spec.get("mipmaps") or []:
                read(name, (spec.get("reads") or {}).get(name) or latest.get(name, "main"),
                     f"pass `{pid}` builds its mip chain")
            if kind == "fullscreen" and spec.get("group") != "final" and not (spec.get("attachments") or []):
                continue  # the runner builds the mip chains, then draws nothing
            for sampler in cp.writer.samplers:
                # A custom texture may stand in for the target; reading the target is the safe guess.
                target = target_for(sampler, spec, cp)
                reads = spec.get("reads") or {}
                read(target, reads.get(target) or latest.get(target, "main"), f"pass `{pid}` samples it")
            for image in cp.writer.images:
                target = image_target(image)
                if target in candidates:
                    for s in ("main", "alt"):
                        keep((target, s), f"pass `{pid}` binds it as image `{image}`")
            colors = sorted(spec.get("attachments") or [], key=lambda a: a.get("slot", 0))
            if kind == "fullscreen" and spec.get("group") != "final":
                full = full_slots(index, spec)
                for slot, a in enumerate(colors):
                    name = a.get("target", "")
                    if a.get("blend", "off") != "off":
                        read(name, a.get("side", "main"), f"pass `{pid}` blends onto it")
                    write(name, a.get("side", "main"), full[slot] if slot < len(full) else False,
                          f"pass `{pid}` may leave some of its pixels unwritten")
            else:
                for a in colors:
                    name = a.get("target", "")
                    if a.get("blend", "off") != "off" or spec.get("blend", "off") != "off":
                        read(name, a.get("side", "main"), f"pass `{pid}` blends onto it")
                    write(name, a.get("side", "main"), False, f"pass `{pid}` draws geometry into it")
                if kind == "geometry":
                    # Its depth attachment: tested against, and written where geometry lands.
                    depth = "shadowtex0" if spec.get("group") == "shadow" else "depthtex0"
                    read(depth, "main", f"pass `{pid}` depth-tests against it")
            for a in colors:
                name = a.get("target", "")
                if name in specs:
                    latest[name] = side(name, a.get("side", "main"))
        elif kind == "copy":
            copy = spec.get("copy")
            if isinstance(copy, dict):
                src, dst = copy.get("from", ""), copy.get("to", "")
                read(src, latest.get(src, "main"), f"pass `{pid}` copies it")
                # A depth snapshot through glCopyImageSubData overwrites every texel of its target.
                whole = (exact_copies and src in specs and dst in specs and specs[src].layout.depth
                         and specs[dst].layout.depth and specs[src].size == specs[dst].size)
                write(dst, "main", whole, f"pass `{pid}` copies into it")
            for c in spec.get("copies") or []:
                target = c.get("target", "")
                read(target, c.get("from", "alt"), f"pass `{pid}` copies it")
                write(target, c.get("to", "main"), target in specs, f"pass `{pid}` copies into it")
        elif kind != "clear":
            for key in list(stale):
                keep(key, f"pass `{pid}` is of kind `{kind}`")
    if not any(p.get("kind") == "fullscreen" and p.get("group") == "final" for p in pipe.passes):
        read("colortex0", latest.get("colortex0", "main"), "the frame presents it")
    skipped = {(n, s) for n in candidates for s in ("main", "alt") if (n, s) not in kept}
    return ClearPlan(frozenset(skipped), kept)


_OUT = re.compile(r"^\s*(?:layout\s*\(\s*location\s*=\s*(\d+)\s*\)\s*)?out\s+\w+\s+(\w+)\s*;")
_CONDITIONAL = re.compile(r"^\s*#\s*(if|ifdef|ifndef|endif)\b")


def _unconditional_outputs(fragment_text: str) -> set[int]:
    """Locations of the outputs a fragment shader declares outside every ``#if`` block and assigns
    somewhere: the flattened text still holds the pack's conditionals, and a draw buffer whose
    output the driver never sees keeps undefined contents."""
    code = code_view(fragment_text)
    depth = 0
    declared: list[tuple[int | None, str]] = []
    for line in code.splitlines():
        m = _CONDITIONAL.match(line)
        if m:
            depth += -1 if m.group(1) == "endif" else 1
            continue
        o = _OUT.match(line)
        if o and depth == 0:
            declared.append((int(o.group(1)) if o.group(1) is not None else None, o.group(2)))
    out = set()
    plain = [name for loc, name in declared if loc is None]
    for loc, name in declared:
        if loc is None:
            named = _OUT_COLOR_NAME.match(name)
            loc = 0 if len(plain) == 1 else (int(named.group(1)) if named else None)
        if loc is not None and re.search(rf"\b{re.escape(name)}\s*(?:\.\s*\w+\s*)?(?:\[[^\]]*\]\s*)?[-+*/]?=(?!=)", code):
            out.add(loc)
    return out
