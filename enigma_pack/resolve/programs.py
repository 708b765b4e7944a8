"""Program families, the fallback table and fallback-chain resolution across layers.

Layers, most specific first (the seed): the selected sub-bundle (an overlay on ``program/``), the
pack's own program set, then the engine pack. At each step of a chain (``gbuffers_water →
gbuffers_terrain → …``, from ``fallback_rule.json``; the engine's copy is the Iris table) the overlay is
tried before the pack; the engine pack is tried with the whole chain last. ``tried`` records every
(layer, program) looked at, so the manifest can say why a pass got its program.
"""

from __future__ import annotations

import difflib
import json
from dataclasses import dataclass, field

import networkx as nx

from ..core.diagnostics import Diagnostics, Span
from ..core.lines import split_lines
from ..parse.layout import ProgramSet


#: The engine's fullscreen vertex shader, used by fullscreen programs that ship only a ``.fsh``.
FULLSCREEN_VSH = "shaders/include/fullscreen.vsh"


@dataclass(frozen=True, slots=True)
class Resolution:
    requested: str
    program: str | None  # resolved program name (None: nothing in any layer)
    layer: str | None  # "bundle/<sub>", "program", "root", "world0", "engine"
    stages: dict  # stage -> pack path (engine files prefixed engine:)
    tried: tuple[str, ...]
    synthesized_vertex: bool = False

    def to_json(self) -> dict:
        return {
            "requested": self.requested,
            "program": self.program,
            "layer": self.layer,
            "tried": list(self.tried),
        }


@dataclass
class FallbackRules:
    fallbacks: dict[str, str | None]
    blend_defaults: dict[str, str]
    spans: dict[str, Span] = field(default_factory=dict)

    def chain(self, name: str) -> list[str]:
        out = [name]
        seen = {name}
        while True:
            nxt = self.fallbacks.get(out[-1])
            if not nxt or nxt in seen:
                return out
            out.append(nxt)
            seen.add(nxt)

    @property
    def known(self) -> set[str]:
        return set(self.fallbacks) | {v for v in self.fallbacks.values() if v}


def load_rules(text: str | None, path: str, diags: Diagnostics, base: FallbackRules | None = None) -> FallbackRules:
    """Parse a ``fallback_rule.json`` (``{"fallbacks": {name: fallback|null}, "blend_defaults": {…}}``)
    over ``base``; cycles and unknown fallbacks are reported."""
    rules = FallbackRules(dict(base.fallbacks) if base else {}, dict(base.blend_defaults) if base else {})
    if text is None:
        return rules
    try:
        data = json.loads(text)
        if not isinstance(data, dict):
            raise ValueError("top level must be an object")
    except (ValueError, json.JSONDecodeError) as exc:
        diags.emit("EP106", Span(path, getattr(exc, "lineno", 1), getattr(exc, "colno", 1)), f"`{path}` is not valid JSON: {exc}")
        return rules
    fb = data.get("fallbacks", {})
    if not isinstance(fb, dict):
        diags.emit("EP264", Span(path, 1, 1), "`fallbacks` must map program names to a fallback name or null")
        fb = {}
    lines = split_lines(text)

    def where(key: str) -> Span:
        for i, line in enumerate(lines, start=1):
            col = line.find(f'"{key}"')
            if col >= 0:
                return Span(path, i, col + 1)
        return Span(path, 1, 1)

    for k, v in fb.items():
        if v is not None and not isinstance(v, str):
            diags.emit("EP264", where(k), f"Fallback of `{k}` must be a program name or null")
            continue
        rules.fallbacks[k] = v
        rules.spans[k] = where(k)
    for k, v in (data.get("blend_defaults") or {}).items():
        rules.blend_defaults[k] = v
    g = nx.DiGraph()
    for k, v in rules.fallbacks.items():
        if v:
            g.add_edge(k, v)
    for cycle in nx.simple_cycles(g):
        first = min(cycle)
        k = cycle.index(first)
        cycle = cycle[k:] + cycle[:k]
        diags.emit(
            "EP265",
            rules.spans.get(first, Span(path, 1, 1)),
            "Fallback rules form a cycle " + " -> ".join(f"`{c}`" for c in cycle + [cycle[0]]),
            help="Make one program of the cycle fall back to null or to a root program",
        )
        for c in cycle:
            rules.fallbacks[c] = None if c == first else rules.fallbacks[c]
    return rules


def program_stages(ps: ProgramSet | None, name: str, disabled: set[str]) -> dict | None:
    if ps is None or name in disabled:
        return None
    return ps.programs.get(name)


def resolve_program(
    name: str,
    layers: list[tuple[str, ProgramSet | None]],
    engine: ProgramSet,
    rules: FallbackRules,
    disabled: set[str],
    diags: Diagnostics,
    *,
    use_chain: bool = True,
    use_engine: bool = True,
    fullscreen: bool = False,
) -> Resolution:
    """Find the program for pass ``name``; see the module docstring for the order."""
    chain = rules.chain(name) if use_chain else [name]
    tried: list[str] = []
    for step in chain:
        for layer_id, ps in layers:
            tried.append(f"{layer_id}:{step}")
            stages = program_stages(ps, step, disabled)
            if not stages:
                continue
            if "vertex" in stages and "fragment" in stages:
                return Resolution(name, step, layer_id, dict(stages), tuple(tried))
            if "fragment" in stages and fullscreen:
                # A fullscreen program without its .vsh gets the engine's fullscreen vertex shader.
                full = dict(stages)
                full["vertex"] = FULLSCREEN_VSH
                return Resolution(name, step, layer_id, full, tuple(tried), synthesized_vertex=True)
            half = "fragment" if "vertex" in stages else "vertex"
            path = stages.get("vertex") or stages.get("fragment")
            diags.emit(
                "EP261",
                Span(path, 1, 1),
                f"Program `{step}` has a {'vertex' if half == 'fragment' else 'fragment'} shader but no {half} shader and is skipped",
                help=f"Add `{step}.{'fsh' if half == 'fragment' else 'vsh'}` or remove the lone file",
            )
    if use_engine:
        for step in chain:
            tried.append(f"engine:{step}")
            stages = engine.programs.get(step)
            if stages and "vertex" in stages and "fragment" in stages:
                return Resolution(name, step, "engine", dict(stages), tuple(tried))
    return Resolution(name, None, None, {}, tuple(tried))


def suggest_program(name: str, known: set[str]) -> str | None:
    near = difflib.get_close_matches(name, sorted(known), n=1, cutoff=0.75)
    return near[0] if near else None
