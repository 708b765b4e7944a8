"""Resolve a parsed pack and a selection into everything the manifest needs (``resolve_pack``).

Order of work (each step's inputs are the previous steps' outputs; the build is a pure function of
the pack's files and the selection):

1. layout, engine pack, fallback rules, include mode;
2. include DAG over every program file (textual, Iris semantics);
3. options discovered on the raw files; profiles from the original ``shaders.properties``; the
   selection (defaults < profile < ``shaderbundle.yml`` < ``-D``);
4. properties files preprocessed with option macros and interpreted;
5. programs resolved per pass through the fallback chain, disabled programs removed;
6. each used program stage flattened (option edits → includes → preprocessor) with a source map;
7. directives read from active code; the pass plan, flip schedule and render-target plan (``plan.py``);
8. materials, custom textures and custom uniforms.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
from dataclasses import dataclass, field
from typing import Mapping

import yaml

from .._paths import pack_path
from ..core.diagnostics import Diagnostics, Span
from ..core.limits import raise_hint
from ..core.lines import split_lines
from ..pack import DirSource, PackPathError, PackSource
from ..parse.ast import PropEntry
from ..parse.layout import PackLayout, ProgramSet, discover_layout
from ..parse.properties import parse_properties
from . import parallel
from . import plan as planner
from .custom_uniforms import resolve_custom_uniforms
from .enabled import evaluate_enabled
from . import flatten as flatten_mod
from .flatten import FlatSource, flatten_stage, subtree_store
from .includes import ENGINE_PREFIX, IncludeGraph
from .macros import STAGE_MACROS, stage_macros, standard_macros
from .materials import build_material_table, fixup_block_text
from .options import apply_options, discover_options, macro_defines, parse_profiles, resolve_selection
from .programs import FULLSCREEN_VSH, FallbackRules, Resolution, load_rules, resolve_program
from .properties import ShaderProperties, feature_macros, interpret_properties
from .properties_pp import preprocess_properties
from .selection import Selection

ROOT = "shaders"


@dataclass
class ProgramBuild:
    """One resolved program: its resolution and its flattened stages."""

    key: str  # unique name in the manifest (the resolved program name, or the pass name for computes)
    resolution: Resolution
    stages: dict[str, FlatSource]
    entry_files: dict[str, str]


@dataclass
class ResolvedPack:
    name: str
    layout: str
    include_mode: str
    selection: dict
    options: dict
    programs: dict[str, ProgramBuild]
    passes: list[dict]
    targets: dict[str, dict]
    shadow: dict
    settings: dict
    properties: ShaderProperties
    materials: dict
    custom_uniforms: list
    textures: list[dict]
    texture_files: dict[str, str]  # manifest-relative dest -> pack path
    graph: IncludeGraph
    program_files: dict[str, list[str]]  # program key -> every file its flattening used
    diagnostics: list = field(default_factory=list)
    images: list[dict] = field(default_factory=list)  # `image.<name>` custom images (plan.plan_images)
    buffers: list[dict] = field(default_factory=list)  # `bufferObject.<index>` SSBOs (plan.plan_buffers)
    option_set: object | None = None  # resolve.options.OptionSet (for lint rules)
    layout_obj: PackLayout | None = None
    fallback_rules: FallbackRules | None = None

    def invalidated(self, changed: set[str]) -> set[str]:
        """Program keys whose output may change when the pack files ``changed`` change.

        A properties file or the layout metadata changes everything; a GLSL file invalidates the
        programs whose include closure contains it (networkx ancestors).
        """
        global_files = {
            f"{ROOT}/shaders.properties", f"{ROOT}/block.properties", f"{ROOT}/item.properties",
            f"{ROOT}/entity.properties", f"{ROOT}/bundle.json", f"{ROOT}/fallback_rule.json",
        }
        if changed & global_files:
            return set(self.programs)
        affected = self.graph.dependants(changed) | set(changed)
        out = set()
        for key, files in self.program_files.items():
            # graph closure covers includes in inactive branches too: a superset, never a miss.
            closure: set[str] = set()
            for f in self.programs[key].entry_files.values():
                closure |= self.graph.closure(f)
            if closure & affected or set(files) & affected:
                out.add(key)
        return out


class _Reader:
    """Reads pack files and engine files (``engine:`` prefix) with confinement errors as diagnostics."""

    def __init__(self, pack: PackSource, engine: PackSource, diags: Diagnostics, cache=None) -> None:
        self.pack = pack
        self.engine = engine
        self.diags = diags
        self.cache = cache
        self._text: dict[str, str | None] = {}

    def _src(self, path: str) -> tuple[PackSource, str]:
        if path.startswith(ENGINE_PREFIX):
            return self.engine, path[len(ENGINE_PREFIX):]
        return self.pack, path

    def exists(self, path: str) -> bool:
        src, p = self._src(path)
        return src.is_file(p)

    def text(self, path: str, encoding: str = "utf-8") -> str | None:
        key = f"{encoding}:{path}"
        if key not in self._text:
            src, p = self._src(path)
            try:
                if self.cache is not None:
                    self._text[key] = self.cache.read_text(src, p, encoding, lambda: src.read_text(p, encoding))
                else:
                    self._text[key] = src.read_text(p, encoding)
            except PackPathError as exc:
                code = {"symlink": "EP103", "parent": "EP103", "absolute": "EP103", "too-large": "EP104"}.get(exc.reason, "EP105")
                detail = f" {exc.detail}" if exc.detail else ""
                words = {"too-large": "too large", "not-a-file": "not a regular file"}.get(exc.reason, exc.reason)
                self.diags.emit(code, Span(path, 1, 1), f"`{path}` cannot be read: {words}{detail}",
                                help=raise_hint(exc.limit) if exc.limit else None)
                self._text[key] = None
            except OSError as exc:
                self.diags.emit("EP105", Span(path, 1, 1), f"`{path}` cannot be read: {exc.strerror or exc}")
                self._text[key] = None
        return self._text[key]

    def escaped(self, path: str) -> bool:
        src, p = self._src(path)
        return src.escapes_root(p)

    def case_match(self, path: str) -> str | None:
        src, p = self._src(path)
        return src.case_insensitive_match(p)

    def kind(self, path: str) -> str | None:
        src, p = self._src(path)
        return src.kind(p)


def _engine_source() -> DirSource:
    return DirSource(pack_path("engine"), limited=False)  # shipped with the tool: no pack ceilings


def _read_selection_file(pack: PackSource, diags: Diagnostics) -> dict:
    for name in ("shaderbundle.yml", f"{ROOT}/shaderbundle.yml"):
        if not pack.is_file(name):
            continue
        span = Span(name, 1, 1)
        try:
            data = yaml.safe_load(pack.read_text(name)) or {}
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            line = mark.line + 1 if mark else 1
            diags.emit("EP268", Span(name, line, 1), f"`{name}` is not valid YAML")
            return {}
        except PackPathError:
            return {}
        if not isinstance(data, dict):
            diags.emit("EP268", span, f"`{name}` must be a mapping")
            return {}
        out: dict = {"span": span}
        for key in ("sub_bundle", "profile"):
            if key in data:
                if data[key] is not None and not isinstance(data[key], str):
                    diags.emit("EP268", span, f"`{key}` in `{name}` must be a name")
                else:
                    out[key] = data[key]
        opts = data.get("options") or {}
        if not isinstance(opts, dict):
            diags.emit("EP268", span, f"`options` in `{name}` must be a mapping of option names to values")
            opts = {}
        out["options"] = {str(k): (str(v).lower() if isinstance(v, bool) else str(v)) for k, v in opts.items()}
        return out
    return {}


def _props_entries(reader: _Reader, path: str, defines: Mapping[str, str] | None, diags: Diagnostics,
                   cache=None) -> tuple[list[PropEntry], bool]:
    if not reader.exists(path):
        return [], False
    text = reader.text(path, "latin-1")
    if text is None:
        return [], False

    def parse(d: Diagnostics, text: str = text) -> list[PropEntry]:
        if defines is not None:
            text = preprocess_properties(text, path, defines, d)
            if path.endswith("block.properties"):
                text = fixup_block_text(text)
        return parse_properties(text, path, d)

    if cache is None:
        return parse(diags), True
    # A pure function of the text and the macros: reused across builds (lark parses are slow).
    key = ("properties", path, hashlib.sha256(text.encode("utf-8", "surrogateescape")).hexdigest(),
           None if defines is None else tuple(sorted(defines.items())))
    return cache.memo(key, diags, parse), True


def _pick_dimension(layout: PackLayout, requested: str | None, diags: Diagnostics) -> tuple[str, ProgramSet]:
    aliases = {
        "overworld": "minecraft:overworld", "nether": "minecraft:the_nether", "the_nether": "minecraft:the_nether",
        "end": "minecraft:the_end", "the_end": "minecraft:the_end",
    }
    if requested:
        if requested in layout.dimensions:
            return requested, layout.dimensions[requested]
        dim = aliases.get(requested, requested)
        folder = layout.dimension_map.get(dim) or layout.dimension_map.get("*")
        if folder is None and dim not in aliases.values():
            diags.emit(
                "EP267",
                None,
                f"Unknown dimension `{requested}`",
                help="Use `overworld`, `nether`, `end` or one of: " + ", ".join(sorted(layout.dimensions) or ["(none)"]),
            )
        if folder:
            return folder, layout.dimensions[folder]
        return layout.base.id, layout.base
    folder = layout.dimension_map.get("minecraft:overworld") or layout.dimension_map.get("*")
    if folder:
        return folder, layout.dimensions[folder]
    return layout.base.id, layout.base


def resolve_pack(source: PackSource, selection: Selection, diags: Diagnostics, cache=None, on_program=None) -> ResolvedPack | None:
    """Resolve ``source`` for ``selection``. ``cache`` (a :class:`~.cache.BuildCache`) makes repeated
    resolves of a changing pack incremental; ``on_program(ProgramBuild)`` is called as soon as each
    program is flattened (lint starts compiling it while the rest of the pack is resolved)."""
    engine_src = _engine_source() if cache is None else cache.engine(_engine_source)
    reader = _Reader(source, engine_src, diags, cache)
    engine_diags = Diagnostics()

    # 1. Fallback rules: the engine's (the Iris table) under the pack's own.
    engine_rules = load_rules(engine_src.read_text(f"{ROOT}/fallback_rule.json"), f"{ENGINE_PREFIX}{ROOT}/fallback_rule.json", engine_diags)
    pack_rules_text = reader.text(f"{ROOT}/fallback_rule.json") if reader.exists(f"{ROOT}/fallback_rule.json") else None
    rules: FallbackRules = load_rules(pack_rules_text, f"{ROOT}/fallback_rule.json", diags, base=engine_rules)
    known = rules.known

    layout = discover_layout(source, known, diags)
    if layout is None:
        return None
    engine_layout = discover_layout(engine_src, known, engine_diags)
    assert engine_layout is not None, engine_diags.sorted()
    engine_set = engine_layout.base
    include_mode = layout.bundle.get("include_mode") or ("once" if layout.kind == "enigma" else "every")
    if include_mode not in ("once", "every"):
        diags.emit("EP106", layout.bundle_span, f"`include_mode` must be `once` or `every`, not `{include_mode}`")
        include_mode = "once" if layout.kind == "enigma" else "every"

    persisted = _read_selection_file(source, diags) if selection.use_selection_file else {}
    sub_name = selection.sub_bundle or persisted.get("sub_bundle")
    sub_set: ProgramSet | None = None
    if sub_name:
        sub_set = layout.sub_bundles.get(sub_name)
        if sub_set is None:
            near = difflib.get_close_matches(sub_name, sorted(layout.sub_bundles), n=1)
            diags.emit(
                "EP266",
                persisted.get("span") if not selection.sub_bundle else None,
                f"Unknown sub-bundle `{sub_name}`" + (f"; did you mean `{near[0]}`?" if near else "")
                + f" (sub-bundles: {', '.join(sorted(layout.sub_bundles)) or 'none'})",
                help="Available: " + (", ".join(sorted(layout.sub_bundles)) or "(none: the pack has no `shaders/bundle/` folders)"),
            )
    dim_id, base_set = _pick_dimension(layout, selection.dimension, diags)

    # 2. Include DAG over every program file of every set (change invalidation sees all of them).
    starts: list[str] = []
    for ps in [layout.base, *layout.sub_bundles.values(), *layout.dimensions.values()]:
        for stages in ps.programs.values():
            starts.extend(stages.values())
        for entries in ps.computes.values():
            starts.extend(p for _, p in entries)
    engine_starts = [ENGINE_PREFIX + p for st in engine_set.programs.values() for p in st.values()]
    engine_starts.append(ENGINE_PREFIX + FULLSCREEN_VSH)
    graph = IncludeGraph.build(
        sorted(starts) + sorted(engine_starts), reader.text, reader.exists, diags, case_match=reader.case_match, escaped=reader.escaped,
        kind=reader.kind
    )

    # 3. Options: discovered on the raw pack files (not the engine library).
    raw_files = {p: n.lines for p, n in graph.nodes.items() if not p.startswith(ENGINE_PREFIX)}
    options = discover_options(raw_files, diags)
    original_entries, has_props = _props_entries(reader, f"{ROOT}/shaders.properties", None, diags, cache)
    profiles = parse_profiles(original_entries, options, diags)
    overrides = dict(persisted.get("options", {}))
    overrides.update(selection.defines)
    sel = resolve_selection(
        options, profiles, profile=selection.profile or persisted.get("profile"), overrides=overrides, diags=diags
    )
    feature_props, feature_glsl = feature_macros(original_entries, diags)
    env = {**standard_macros(), **feature_glsl}
    pdefines = {**env, **macro_defines(options, sel)}
    pdefines = {k: (v if v != "" else "1") for k, v in pdefines.items()}

    # Stage flattening (step 6) needs only the graph, the options and the macros: defined here so
    # that large packs can start it in worker processes before steps 4 and 5.
    edited: dict[str, list[str]] = {}

    def file_lines(path: str) -> list[str]:
        if path not in edited:
            node = graph.nodes.get(path)
            lines = node.lines if node else split_lines(reader.text(path) or "")
            edited[path] = lines if path.startswith(ENGINE_PREFIX) else apply_options(path, lines, options, sel.values)
        return edited[path]

    sources: dict = {}  # path -> the file's lines, loaded and scanned once for every stage
    options_shape = (
        tuple(sorted(options.booleans)),
        tuple(sorted((name, str(opt.default)) for name, opt in options.strings.items())),
    )
    # Shared headers preprocessed once per macro state, replayed in every stage after (Iris layout).
    subtrees = None
    if flatten_mod.SUBTREE_MEMO:
        # The build cache keeps the entries across builds (watch's lives as long as it watches),
        # filed under their closure's content.
        kept = cache.subtrees if cache is not None else None
        subtrees = subtree_store(graph, file_lines, [*env, *STAGE_MACROS.values()], kept,
                                 (tuple(sorted(sel.values.items())), options_shape))

    def stage_job(stage: str, path: str) -> tuple:
        """(cache key, entry, defines, include-once, stage) of one stage to flatten; engine files
        are named with their prefix, so they never collide with pack files."""
        defines = {**env, **stage_macros(stage)}
        # The engine library is written for include-once (its bundle.json), whatever the pack uses.
        once = include_mode == "once" or path.startswith(ENGINE_PREFIX)
        key = None
        if cache is not None:
            closure = sorted(graph.closure(path))
            # Everything the flattened text depends on: the files of the closure (content), the
            # macros the stage starts with, the option values and which options exist (the option
            # edits of `file_lines` read both).
            key = (
                "flatten", path, stage, once, tuple(sorted(sel.values.items())),
                tuple((p, graph.nodes[p].sha256) for p in closure if p in graph.nodes),
                tuple(sorted(defines.items())), options_shape,
            )
        return key, path, defines, once, stage

    def run_job(job: tuple, d: Diagnostics) -> FlatSource | None:
        _, full, defines, once, _ = job
        return flatten_stage(full, graph, file_lines, defines, once, d, sources, subtrees)

    def run_job_ahead(job: tuple, d: Diagnostics) -> FlatSource | None:
        fs = run_job(job, d)
        if fs is not None:
            planner.precompute_facts(fs, job[4])
        return fs

    if cache is not None and on_program is None:
        # The pack stages the plan will likely ask for start flattening on every core (where that
        # pays) while the properties are read; disabled programs are not known yet and are
        # flattened for nothing (a guess that only costs time).
        layered = [ps for ps in (sub_set, base_set) if ps is not None]

        def present(name: str) -> bool:
            return any(name in ps.programs for ps in layered)

        jobs = [stage_job(stage, path)
                for name in planner.likely_programs(rules, present)
                for stages in [next(ps.programs[name] for ps in layered if name in ps.programs)]
                for stage, path in sorted(stages.items()) if path]
        jobs += [stage_job("compute", path) for ps in layered
                 for entries in ps.computes.values() for _, path in entries]
        parallel.prefetch(cache, jobs, run_job_ahead)

    # 4. Properties files (shaders.properties sees every supported feature flag, the others only
    # the pack's optional ones, as in Iris).
    sdefines = {**pdefines, **feature_props}
    entries, _ = _props_entries(reader, f"{ROOT}/shaders.properties", sdefines, diags, cache)
    props = interpret_properties(entries, diags)

    # 5. Disabled programs.
    bool_values = {n: sel.values.get(n) == "true" for n in options.booleans}
    disabled: set[str] = set(sel.disabled_programs)
    for prog, (expr, span) in sorted(props.enabled.items()):
        if not evaluate_enabled(expr, span, bool_values, diags):
            disabled.add(prog.split("/")[-1] if "/" not in prog or prog.startswith(dim_id + "/") else prog)
    for prog in sorted(disabled):
        diags.emit("EP269", None, f"Program `{prog}` is disabled by the selection")

    # 6. Programs per pass, flattened.
    layers: list[tuple[str, ProgramSet | None]] = []
    if sub_set is not None:
        layers.append((sub_set.id, sub_set))
    layers.append((base_set.id, base_set))
    def flatten(entry_files: dict[str, str]) -> dict[str, FlatSource]:
        out = {}
        for stage, path in sorted(entry_files.items()):
            if path is None:
                continue
            job = stage_job(stage, path)
            if cache is None:
                fs = run_job(job, diags)
            else:
                fs = cache.memo(job[0], diags, lambda d, job=job: run_job(job, d))
            if fs is not None:
                out[stage] = fs
        return out

    def with_engine_prefix(res: Resolution) -> Resolution:
        if res.layer == "engine" or res.synthesized_vertex:
            stages = {}
            for st, p in res.stages.items():
                if p is None:
                    continue
                is_engine = res.layer == "engine" or (st == "vertex" and res.synthesized_vertex)
                stages[st] = ENGINE_PREFIX + p if is_engine and not p.startswith(ENGINE_PREFIX) else p
            return dataclasses.replace(res, stages=stages)
        return res

    programs: dict[str, ProgramBuild] = {}

    def build_program(pass_name: str, **kw) -> ProgramBuild | None:
        res = with_engine_prefix(resolve_program(pass_name, layers, engine_set, rules, disabled, diags, **kw))
        if res.program is None:
            return None
        key = res.program if res.layer != "engine" else f"engine_{res.program}"
        if res.synthesized_vertex:
            key = res.program
        if key in programs:
            pb = programs[key]
            return ProgramBuild(key, res, pb.stages, pb.entry_files)
        stages = flatten(res.stages)
        pb = ProgramBuild(key, res, stages, dict(res.stages))
        programs[key] = pb
        if on_program is not None:
            on_program(pb)
        return pb

    def build_compute(slot: str) -> list[ProgramBuild]:
        out = []
        for ps in [sub_set, base_set]:
            if ps is None or slot not in ps.computes:
                continue
            for name, path in ps.computes[slot]:
                if name in disabled:
                    continue
                # `composite.csh` shares its stem with the fragment program `composite`: its key
                # (and pass id) is `composite_compute`; lettered computes keep their stem.
                key = f"{name}_compute" if name == slot else name
                res = Resolution(name, name, ps.id, {"compute": path}, (f"{ps.id}:{name}",))
                if key not in programs:
                    programs[key] = ProgramBuild(key, res, flatten({"compute": path}), {"compute": path})
                    if on_program is not None:
                        on_program(programs[key])
                out.append(programs[key])
            break  # the overlay's computes replace the base's for that slot
        return out

    plan = planner.plan_passes(
        layout=layout,
        base_set=base_set,
        sub_set=sub_set,
        props=props,
        rules=rules,
        build_program=build_program,
        build_compute=build_compute,
        disabled=disabled,
        diags=diags,
    )
    if cache is not None:
        cache.end_prefetch()  # every stage the plan wanted is in; the rest was a wrong guess

    # 8. Materials, textures, custom uniforms.
    block, has_block = _props_entries(reader, f"{ROOT}/block.properties", pdefines, diags, cache)
    item, _ = _props_entries(reader, f"{ROOT}/item.properties", pdefines, diags, cache)
    entity, _ = _props_entries(reader, f"{ROOT}/entity.properties", pdefines, diags, cache)
    if cache is None:
        materials = build_material_table(block, item, entity, diags, path_present=has_block)
    else:
        # A pure function of the three files' text and the macros (Photon: ~1,700 lark parses).
        def text_key(name: str) -> str | None:
            path = f"{ROOT}/{name}.properties"
            text = reader.text(path, "latin-1") if reader.exists(path) else None
            return None if text is None else hashlib.sha256(text.encode("utf-8", "surrogateescape")).hexdigest()

        mkey = ("materials", tuple(text_key(n) for n in ("block", "item", "entity")),
                tuple(sorted(pdefines.items())), has_block)
        materials = cache.memo(mkey, diags, lambda d: build_material_table(block, item, entity, d, path_present=has_block))
    custom = resolve_custom_uniforms(props.custom_uniform_entries, diags)
    textures, texture_files = planner.plan_textures(props, plan, reader, layout, diags)
    images = planner.plan_images(props, diags)
    buffers = planner.plan_buffers(props, diags)

    program_files = {k: sorted({f for fs in pb.stages.values() for f in fs.included}) for k, pb in programs.items()}
    selection_json = {
        "profile": sel.profile,
        "sub_bundle": sub_set.id.split("/", 1)[1] if sub_set else None,
        "dimension": dim_id,
        "disabled_programs": sorted(disabled),
    }
    options_json = {
        "values": dict(sorted(sel.values.items())),
        "changed": dict(sorted(sel.changed.items())),
        "booleans": sorted(options.booleans),
        "strings": {n: {"default": o.default, "allowed": list(o.allowed)} for n, o in sorted(options.strings.items())},
        "profiles": sorted(profiles),
    }
    return ResolvedPack(
        name=source.name,
        layout=layout.kind,
        include_mode=include_mode,
        selection=selection_json,
        options=options_json,
        programs=programs,
        passes=plan.passes,
        targets=plan.targets,
        shadow=plan.shadow,
        settings=plan.settings,
        properties=props,
        materials=materials.to_json(),
        custom_uniforms=[c.to_json() for c in custom],
        textures=textures,
        images=images,
        buffers=buffers,
        texture_files=texture_files,
        graph=graph,
        program_files=program_files,
        option_set=options,
        layout_obj=layout,
        fallback_rules=rules,
    )

