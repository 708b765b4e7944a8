"""Pack-level lint rules over a resolved pack: the mistakes a serious author wants caught before the
game loads the pack. Each rule is a function ``rule(resolved, diags)``; ``RULES`` runs them in order.

Rules that the front end already reports while resolving (unknown properties keys, ambiguous options,
a block state claimed twice, Iris-strictness warnings of directives, blend overrides for buffers a
program does not write) are not repeated here.
"""

from __future__ import annotations

import difflib
import re
from typing import Callable

from ..core.diagnostics import Diagnostics, Span
from ..core.vocabulary import SAMPLER_ALIASES
from ..parse.layout import ARRAY_GROUPS, array_slot
from ..resolve.plan.facts import fs_memo
from .glsl_rules import check_file_layout, check_glsl

_IDENT_RE = re.compile(r"[A-Za-z_]\w*")
_DEFINE_LINE_RE = re.compile(r"^\s*(?://+\s*)?#\s*define\s+([A-Za-z_]\w*)")


def _known_programs(resolved) -> set[str]:
    known = set(resolved.fallback_rules.known) if resolved.fallback_rules else set()
    known |= {f"{g}{'' if i == 0 else i}" for g in ARRAY_GROUPS for i in range(100)}
    return known


def rule_property_program_names(resolved, diags: Diagnostics) -> None:
    """`blend.X`, `alphaTest.X`, `scale.X`, `flip.X.*`, `program.X.enabled` must name a program."""
    props = resolved.properties
    known = _known_programs(resolved)
    flip_known = known | {f"{g}_pre" for g in ("begin", "prepare", "deferred", "composite", "shadowcomp")}
    # (key prefix, program name to look up, the name as written, span, the names it may be)
    checks: list[tuple[str, str, str, Span | None, set[str]]] = []
    for name, span in props.blend_spans.items():
        checks.append(("blend", name, name, span, known))
    for (name, _idx), span in props.buffer_blend_spans.items():
        checks.append(("blend", name, name, span, known))
    for name, (_expr, span) in props.enabled.items():
        checks.append(("program", name.split("/")[-1], name, span, known))
    for name in props.alpha_test:
        checks.append(("alphaTest", name, name, props.key_spans.get(("alphaTest", name)), known))
    for name in props.scale:
        checks.append(("scale", name, name, props.key_spans.get(("scale", name)), known))
    for name in props.flips:
        checks.append(("flip", name, name, props.key_spans.get(("flip", name)), flip_known))
    seen = set()
    for prefix, name, written, span, pool in checks:
        if name in pool or (prefix, written) in seen:
            continue
        seen.add((prefix, written))
        near = difflib.get_close_matches(name, sorted(pool), n=1, cutoff=0.75)
        diags.emit(
            "EP300",
            span or Span("shaders/shaders.properties", 1, 1),
            f"`{prefix}.{written}…` names no program",
            help=f"Did you mean `{near[0]}`?" if near else "Use a program name such as `gbuffers_water` or `composite1`",
        )


def rule_half_programs(resolved, diags: Diagnostics) -> None:
    """Every program file set with only one of its vertex/fragment halves."""
    layout = resolved.layout_obj
    if layout is None:
        return
    sets = [layout.base, *layout.sub_bundles.values(), *layout.dimensions.values()]
    for ps in sets:
        for name, stages in sorted(ps.programs.items()):
            fullscreen = array_slot(name) is not None or name == "final"
            if "vertex" in stages and "fragment" not in stages:
                diags.emit(
                    "EP261",
                    Span(stages["vertex"], 1, 1),
                    f"Program `{name}` has a vertex shader but no fragment shader and is skipped",
                    help=f"Add `{name}.fsh` or remove the lone file",
                )
            elif "fragment" in stages and "vertex" not in stages and not fullscreen:
                diags.emit(
                    "EP261",
                    Span(stages["fragment"], 1, 1),
                    f"Program `{name}` has a fragment shader but no vertex shader and is skipped",
                    help=f"Add `{name}.vsh` or remove the lone file",
                )


def _first_writer(resolved, target: str) -> tuple[str | None, Span | None]:
    for p in resolved.passes:
        for a in p.get("attachments", []):
            if a["target"] == target:
                prog = resolved.programs.get(p.get("program", ""))
                frag = prog.entry_files.get("fragment") if prog else None
                return p["id"], (Span(frag, 1, 1) if frag and not frag.startswith("engine:") else None)
    return None, None


def rule_target_flow(resolved, diags: Diagnostics) -> None:
    """Colour buffers written but never read, and buffers read but never written."""
    final_out = {"colortex0"}
    # A sampler a custom texture replaces (`texture.<stage>.colortex7 = …`) reads that texture.
    replaced = {p["id"]: {SAMPLER_ALIASES.get(n, n) for n in p.get("textures", [])} for p in resolved.passes}
    for name, t in sorted(resolved.targets.items()):
        if t["kind"] not in ("colortex", "shadowcolor"):
            continue
        writers = [w for w in t["written_by"]]
        readers = [r for r in t["sampled_by"] if name not in replaced.get(r, ())]
        if writers and not readers and name not in final_out:
            pid, span = _first_writer(resolved, name)
            if span is None:
                continue  # only the engine writes it: not the author's concern
            diags.emit(
                "EP301",
                span,
                f"`{name}` is written by `{pid}` but no program reads it",
                notes=["written by " + ", ".join(f"`{w}`" for w in writers)],
                help=f"Remove `{name[8:] if name.startswith('colortex') else name}` from the draw buffers, or sample it where it is needed",
            )
        if readers and not writers:
            spans = []
            for p in resolved.passes:
                if p["id"] in readers:
                    prog = resolved.programs.get(p.get("program", ""))
                    for f in (prog.entry_files.values() if prog else []):
                        if f and not f.startswith("engine:"):
                            spans.append(f)
            diags.emit(
                "EP302",
                Span(spans[0], 1, 1) if spans else None,
                f"`{name}` is sampled but no pass writes it; it only ever holds its clear colour",
                notes=["sampled by " + ", ".join(f"`{r}`" for r in readers)],
                help="Write it from an earlier pass, or read the buffer that holds the data",
            )


def rule_include_style(resolved, diags: Diagnostics) -> None:
    """`#include <…>`, unquoted includes and trailing text after the closing quote."""
    for path, node in sorted(resolved.graph.nodes.items()):
        if path.startswith("engine:"):
            continue
        for s in node.includes:
            if s.quoted == "<":
                diags.emit(
                    "EP303",
                    s.span,
                    f"`#include <{s.target}>` uses angle brackets",
                    help=f'Write `#include "{s.target}"`: angle brackets are not a search path here, and glslang-based tools reject them',
                )
            elif s.quoted == "":
                diags.emit("EP303", s.span, f"`#include {s.target}` is not quoted", help=f'Write `#include "{s.target}"`')
            if s.trailing:
                diags.emit(
                    "EP304",
                    s.span,
                    f"Text after the include path: `{s.trailing}`",
                    help="Put the comment on its own line: Iris reads the rest of the line as part of the path when quotes are missing",
                )


def rule_unreferenced_options(resolved, diags: Diagnostics) -> None:
    """String options whose name appears nowhere but on their own `#define` line."""
    opts = resolved.option_set
    if opts is None:
        return
    counts: dict[str, int] = {}
    for path, node in resolved.graph.nodes.items():
        if path.startswith("engine:"):
            continue
        for line in node.lines:
            m = _DEFINE_LINE_RE.match(line)
            body = line[m.end():] if m else line
            for w in _IDENT_RE.findall(body.split("//", 1)[0] if m else body):
                counts[w] = counts.get(w, 0) + 1
    props_refs = set()
    for key in list(resolved.properties.enabled):
        props_refs.add(key)
    for name, opt in sorted(opts.strings.items()):
        if counts.get(name, 0) == 0:
            diags.emit(
                "EP305",
                opt.locations[0] if opt.locations else None,
                f"Option `{name}` is never used",
                help="Use it in code or an `#if`, or delete it (it still shows in the options screen)",
            )


def rule_glsl(resolved, diags: Diagnostics) -> None:
    """GLSL source rules of ``glsl_rules.py`` (reserved words, `#version`/`#extension` placement)."""
    entries = set()
    for key, pb in sorted(resolved.programs.items()):
        for stage, fs in sorted(pb.stages.items()):
            # A pure function of the stage: kept with it in the build cache (a warm lint skips it).
            fs_memo(fs, f"lint.glsl.{stage}", diags,
                    lambda d, fs=fs, stage=stage: check_glsl(fs.lines, fs.expanded, stage, d, version=fs.version))
        entries.update(f for f in pb.entry_files.values() if f and not f.startswith("engine:"))
    for path in sorted(entries):
        node = resolved.graph.nodes.get(path)
        if node is not None:
            check_file_layout(path, node.lines, diags)


RULES: tuple[Callable, ...] = (
    rule_property_program_names,
    rule_half_programs,
    rule_target_flow,
    rule_include_style,
    rule_unreferenced_options,
    rule_glsl,
)


def run_rules(resolved, diags: Diagnostics) -> None:
    for rule in RULES:
        rule(resolved, diags)
