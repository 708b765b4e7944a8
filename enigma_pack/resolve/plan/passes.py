"""Turn a pack's programs into the pass plan in frame order: one pass spec per pass, plus the plan's
targets, shadow and pack settings.

Frame order follows the seed and Iris. Only what the built-in
scene draws is planned (sky, terrain solid/cutout, water, clouds, weather, the shadow pass when
something samples it): entities, hands and particles have no geometry in the scene, so they get no
pass. The flip schedule is :mod:`.flips`, the render-target plan :mod:`.targets`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import yaml

from ..._paths import pack_path
from ...core.diagnostics import Diagnostics, Span
from ...parse.layout import PackLayout, ProgramSet
from ..directives import DirectiveState, apply_const_directives
from ..programs import FallbackRules
from ..properties import BlendMode, ShaderProperties, parse_blend
from .facts import ProgramFacts
from .flips import schedule_flips
from .targets import pack_settings, plan_targets, shadow_settings

ROOT = "shaders"
FULLSCREEN_GROUPS = ("begin", "shadowcomp", "prepare", "deferred", "composite")

#: Geometry passes of the built-in scene: (pass id = requested program, geometry, render stage, phase).
#: Phase decides which flip state a geometry pass writes with (§8.3): "opaque" → after prepare,
#: "translucent" → after deferred.
SKY_PASSES = (
    ("gbuffers_skybasic", "sky", "SKY", "opaque"),
    ("gbuffers_skytextured", "sky_textured", "SUN", "opaque"),
)
OPAQUE_PASSES = (
    ("gbuffers_terrain_solid", "terrain_solid", "TERRAIN_SOLID", "opaque"),
    ("gbuffers_terrain_cutout", "terrain_cutout", "TERRAIN_CUTOUT", "opaque"),
)
TRANSLUCENT_PASSES = (
    ("gbuffers_water", "terrain_translucent", "TERRAIN_TRANSLUCENT", "translucent"),
    ("gbuffers_clouds", "clouds", "CLOUDS", "translucent"),
    ("gbuffers_weather", "weather", "RAIN_SNOW", "translucent"),
)
SHADOW_PASSES = (
    ("shadow_solid", "terrain_solid", "TERRAIN_SOLID"),
    ("shadow_cutout", "terrain_cutout", "TERRAIN_CUTOUT"),
    ("shadow_water", "terrain_translucent", "TERRAIN_TRANSLUCENT"),
)

ALPHA_BLEND = BlendMode(True, "SRC_ALPHA", "ONE_MINUS_SRC_ALPHA", "ONE", "ONE_MINUS_SRC_ALPHA")
ADDITIVE = BlendMode(True, "SRC_ALPHA", "ONE", "ONE", "ZERO")
GEOMETRY_BLEND = {
    "sky_textured": ADDITIVE,
    "terrain_translucent": ALPHA_BLEND,
    "clouds": ALPHA_BLEND,
    "weather": ALPHA_BLEND,
}
GEOMETRY_STATE = {
    # geometry: (depth test, depth write, cull)
    "sky": ("LEQUAL", False, "NONE"),
    "sky_textured": ("LEQUAL", False, "NONE"),
    "terrain_solid": ("LEQUAL", True, "BACK"),
    "terrain_cutout": ("LEQUAL", True, "NONE"),
    # Back faces culled as in vanilla: the mesh carries an explicit underside for water, and two
    # coplanar surfaces with culling off z-fight when seen from below.
    "terrain_translucent": ("LEQUAL", True, "BACK"),
    "clouds": ("LEQUAL", True, "BACK"),
    "weather": ("LEQUAL", False, "NONE"),
}
DEFAULT_ALPHA_TEST = {"terrain_cutout": ("GREATER", 0.1), "clouds": ("GREATER", 0.1), "weather": ("GREATER", 0.1)}


@dataclass
class Plan:
    passes: list[dict] = field(default_factory=list)
    targets: dict[str, dict] = field(default_factory=dict)
    shadow: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)


def load_defaults() -> dict:
    # The engine's own file (not pack input): libyaml's loader where PyYAML has it, ~6× faster.
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    return yaml.load((pack_path("engine") / ROOT / "defaults.yaml").read_text(encoding="utf-8"), Loader=loader)


def _slot_names(group: str) -> list[str]:
    return [group] + [f"{group}{i}" for i in range(1, 100)]


FULLSCREEN_GROUPS = ("setup", "begin", "shadowcomp", "prepare", "deferred", "composite", "final")


def likely_programs(rules, present: Callable[[str], bool]) -> list[str]:
    """The pack programs the plan will most likely ask for, to flatten ahead on every core
    (``parallel.prefetch``): each fullscreen slot program the pack has, and for each geometry pass
    the first program of its fallback chain the pack has. A wrong guess only costs time.
    """
    out = [name for group in FULLSCREEN_GROUPS for name in _slot_names(group) if present(name)]
    for p in (*SKY_PASSES, *OPAQUE_PASSES, *TRANSLUCENT_PASSES, *SHADOW_PASSES):
        out += [name for name in rules.chain(p[0]) if present(name)][:1]
    return list(dict.fromkeys(out))

def plan_passes(
    *,
    layout: PackLayout,
    base_set: ProgramSet,
    sub_set: ProgramSet | None,
    props: ShaderProperties,
    rules: FallbackRules,
    build_program: Callable,
    build_compute: Callable,
    disabled: set[str],
    diags: Diagnostics,
) -> Plan:
    defaults = load_defaults()
    program_facts = ProgramFacts(diags)
    plan = Plan()
    entries: list[dict] = []  # raw pass entries before flips: {"spec": dict, "pb": ProgramBuild}

    def add_fullscreen(group: str) -> None:
        for name in _slot_names(group):
            for cpb in build_compute(name):
                entries.append({"id": cpb.key, "kind": "compute", "group": group, "pb": cpb, "slot": name})
            if group == "setup":
                continue
            pb = build_program(name, use_chain=False, use_engine=False, fullscreen=True)
            if pb is not None:
                entries.append({"id": name, "kind": "fullscreen", "group": group, "pb": pb})

    def add_geometry(pass_id: str, geometry: str, stage: str, phase: str, group: str = "gbuffers") -> None:
        pb = build_program(pass_id)
        if pb is None:
            diags.emit("EP260", None, f"No program for pass `{pass_id}` in any layer", notes=[])
            return
        entries.append({"id": pass_id, "kind": "geometry", "group": group, "geometry": geometry,
                        "render_stage": stage, "phase": phase, "pb": pb})

    # setup (once), shadow computes, clears, begin
    add_fullscreen("setup")
    for cpb in build_compute("shadow"):
        entries.append({"id": cpb.key, "kind": "compute", "group": "shadow", "pb": cpb, "slot": "shadow"})
    entries.append({"id": "clear", "kind": "clear", "group": "frame"})
    add_fullscreen("begin")
    shadow_index = len(entries)  # shadow geometry is inserted here once we know whether it is needed
    add_fullscreen("shadowcomp")
    add_fullscreen("prepare")
    if props.booleans.get("sky", True):
        for p in SKY_PASSES:
            if p[0] == "gbuffers_skytextured" and not (props.booleans.get("sun", True) or props.booleans.get("moon", True)):
                continue
            add_geometry(*p)
    for p in OPAQUE_PASSES:
        add_geometry(*p)
    snapshot_index = len(entries)
    add_fullscreen("deferred")
    for p in TRANSLUCENT_PASSES:
        if p[0] == "gbuffers_clouds" and props.enums.get("clouds") == "off":
            continue
        add_geometry(*p)
    add_fullscreen("composite")
    for cpb in build_compute("final"):
        entries.append({"id": cpb.key, "kind": "compute", "group": "final", "pb": cpb, "slot": "final"})
    final_pb = build_program("final", fullscreen=True)
    if final_pb is not None:
        entries.append({"id": "final", "kind": "fullscreen", "group": "final", "pb": final_pb})
    else:
        diags.emit("EP260", None, "No program for pass `final` in any layer")

    # What is sampled anywhere decides the shadow pass and the depth snapshots.
    sampled: set[str] = set()
    for e in entries:
        if "pb" in e:
            sampled |= program_facts.of(e["pb"])["samples"]
    shadow_flag = props.booleans.get("shadow.enabled")
    has_pack_shadow = any(
        n in ps.programs for ps in (base_set, sub_set) if ps is not None for n in ("shadow", "shadow_solid", "shadow_cutout", "shadow_water")
    )
    wants_shadow = any(t.startswith(("shadowtex", "shadowcolor")) for t in sampled)
    shadow_enabled = shadow_flag is True or (shadow_flag is None and wants_shadow and (has_pack_shadow or True))
    shadow_entries: list[dict] = []
    if shadow_enabled:
        for pid, geometry, stage in SHADOW_PASSES:
            if pid == "shadow_water" and props.booleans.get("shadowTranslucent") is False:
                continue
            if pid != "shadow_water" and props.booleans.get("shadowTerrain") is False:
                continue
            if pid == "shadow_water" and "shadowtex1" in sampled:
                shadow_entries.append({"id": "shadowtex1_snapshot", "kind": "copy", "group": "shadow",
                                       "copy": {"from": "shadowtex0", "to": "shadowtex1"}})
            pb = build_program(pid)
            if pb is None:
                continue
            shadow_entries.append({"id": pid, "kind": "geometry", "group": "shadow", "geometry": geometry,
                                   "render_stage": stage, "phase": "shadow", "pb": pb})
        for e in shadow_entries:
            if "pb" in e:
                sampled |= program_facts.of(e["pb"])["samples"]
    snapshots = []
    # depthtex2 is taken before the (absent) solid hand, depthtex1 just before translucents (§7.3).
    if "depthtex2" in sampled:
        snapshots.append({"id": "depthtex2_snapshot", "kind": "copy", "group": "gbuffers", "copy": {"from": "depthtex0", "to": "depthtex2"}})
    if "depthtex1" in sampled:
        snapshots.append({"id": "depthtex1_snapshot", "kind": "copy", "group": "gbuffers", "copy": {"from": "depthtex0", "to": "depthtex1"}})
    entries[snapshot_index:snapshot_index] = snapshots
    entries[shadow_index:shadow_index] = shadow_entries

    # Pack-wide const directives, in Iris's scan order (later wins): shadowcomp, begin, prepare,
    # single programs, deferred, composite — fragment sources only.
    state = DirectiveState()
    order = {"shadowcomp": 0, "begin": 1, "prepare": 2, "shadow": 3, "gbuffers": 3, "final": 3, "deferred": 4, "composite": 5}
    seen_programs: set[str] = set()
    for e in sorted([e for e in entries if "pb" in e and e["kind"] != "compute"], key=lambda e: order.get(e["group"], 3)):
        pb = e["pb"]
        if pb.key in seen_programs:
            continue
        seen_programs.add(pb.key)
        apply_const_directives(state, program_facts.of(pb)["consts"], diags)

    # Build pass specs.
    for e in entries:
        spec = _pass_spec(e, props, rules, program_facts, diags)
        e["spec"] = spec
    schedule_flips(entries, props)
    plan.passes = [e["spec"] for e in entries]
    plan.targets = plan_targets(entries, state, defaults, props, sampled, shadow_enabled, diags)
    plan.shadow = shadow_settings(state, defaults, shadow_enabled)
    plan.settings = pack_settings(state, defaults, props)
    # End-of-frame copies keep history buffers consistent (§8.3).
    final_flipped = entries[-1].get("_flipped_after", set()) if entries else set()
    copies = []
    for i in sorted(final_flipped):
        t = plan.targets.get(f"colortex{i}")
        if t is not None and not t["clear"]:
            copies.append({"from": "alt", "to": "main", "target": f"colortex{i}"})
    if copies:
        plan.passes.append({"id": "end_of_frame", "kind": "copy", "group": "frame", "copies": copies})
    return plan


def _pass_spec(
    e: dict, props: ShaderProperties, rules: FallbackRules, program_facts: ProgramFacts, diags: Diagnostics
) -> dict:
    kind = e["kind"]
    spec: dict = {"id": e["id"], "kind": kind, "group": e["group"]}
    if kind == "clear":
        return spec
    if kind == "copy":
        spec["copy"] = e["copy"]
        return spec
    pb = e["pb"]
    facts = program_facts.of(pb)
    spec["program"] = pb.key
    spec["resolution"] = pb.resolution.to_json()
    spec["samples"] = sorted(facts["samples"])
    if kind == "compute":
        pd = facts["program"]
        spec["work_groups"] = pd.get("work_groups")
        spec["work_groups_render"] = pd.get("work_groups_render")
        if spec["work_groups"] is None and spec["work_groups_render"] is None:
            spec["work_groups_render"] = [1.0, 1.0]
        spec["texture_stage"] = _texture_stage(e["group"])
        return spec
    cd = facts.get("comment")
    shadowish = e["group"] in ("shadow", "shadowcomp")
    declared = cd is not None and cd.draw_buffers is not None
    draw = list(cd.draw_buffers) if declared else ([0, 1] if shadowish else [0])
    spec["draw_buffers"] = draw
    spec["draw_buffers_declared"] = declared
    target_prefix = "shadowcolor" if shadowish else "colortex"
    if shadowish:
        for i in draw:
            if i > 7:
                diags.emit(
                    "EP247",
                    cd.spans.get(cd.draw_buffers_key or "RENDERTARGETS") if cd else None,
                    f"Shadow program `{pb.key}` writes `shadowcolor{i}`, but there are only 8 shadow colour buffers",
                )
    # Blend: pass id first, then the resolved program name.
    names = [e["id"], pb.resolution.program] if pb.resolution.program != e["id"] else [e["id"]]
    geometry = e.get("geometry")
    glob: BlendMode | None = None
    for n in names:
        if n in props.blend:
            glob = props.blend[n]
            break
    if glob is None:
        for n in names:
            if n in rules.blend_defaults:
                glob = parse_blend(rules.blend_defaults[n], Span(f"engine:{ROOT}/fallback_rule.json", 1, 1), Diagnostics())
                break
    if glob is None:
        glob = GEOMETRY_BLEND.get(geometry or "", BlendMode(False))
    per: dict[int, BlendMode] = {}
    per_prog = None
    for n in names:
        if n in props.buffer_blend:
            per_prog = n
            per = props.buffer_blend[n]
            break
    attachments = []
    for slot, idx in enumerate(draw):
        blend = per.get(idx, glob)
        attachments.append({"slot": slot, "target": f"{target_prefix}{idx}", "blend": blend.to_json()})
    for idx in sorted(per):
        if idx not in draw:
            diags.emit(
                "EP247",
                props.buffer_blend_spans.get((per_prog, idx)),
                f"Blend override for `colortex{idx}` but `{e['id']}` does not write it",
                notes=[f"`{e['id']}` writes " + ", ".join(f"`colortex{i}`" for i in draw)],
                help="Remove the override or add the buffer to the program's `RENDERTARGETS`",
            )
    spec["blend"] = glob.to_json()
    spec["blend_op"] = (cd.blend_op if cd and cd.blend_op else "ADD")
    spec["attachments"] = attachments
    if kind == "geometry":
        test, write, cull = GEOMETRY_STATE[geometry]
        spec["geometry"] = geometry
        spec["render_stage"] = e["render_stage"]
        alpha = DEFAULT_ALPHA_TEST.get(geometry)
    else:
        test, write, cull = "OFF", False, "NONE"
        alpha = None
    if cd is not None:
        if cd.depth_test:
            test = cd.depth_test
        if cd.depth_write is not None:
            write = cd.depth_write
        if cd.cull_face:
            cull = cd.cull_face
    for n in names:
        if n in props.alpha_test:
            alpha = props.alpha_test[n]
            break
    spec["depth"] = {"test": test, "write": write}
    spec["cull"] = cull
    spec["alpha_test"] = None if alpha is None else {"func": alpha[0], "ref": alpha[1]}
    spec["mipmaps"] = [f"colortex{i}" for i in sorted(facts["program"].get("mipmap", []))]
    spec["texture_stage"] = _texture_stage(e["group"])
    for n in names:
        if n in props.scale:
            spec["scale"] = list(props.scale[n])
            break
    spec["compute_eligible"] = kind == "fullscreen" and not facts["derivatives"] and not facts["discard"] and all(
        a["blend"] == "off" for a in attachments
    )
    return spec


def _texture_stage(group: str) -> str:
    return {"shadow": "gbuffers", "gbuffers": "gbuffers", "final": "composite"}.get(group, group)

