"""The pass plan in frame order, the ping-pong flip schedule and the render-target plan.

Frame order follows the seed and Iris (IRIS-FORMAT.md §7.3, DESIGN.md §5). Only what the built-in
scene draws is planned (sky, terrain solid/cutout, water, clouds, weather, the shadow pass when
something samples it): entities, hands and particles have no geometry in the scene, so they get no
pass. Targets are planned from what active programs write or sample, nothing more.
"""

from __future__ import annotations

import difflib
import json
from dataclasses import dataclass, field
from typing import Callable

import yaml

from .._paths import pack_path
from ..core.diagnostics import Diagnostics, Span
from ..parse.layout import PackLayout, ProgramSet
from .glsl_scan import scan
from .programs import FallbackRules
from .properties import BlendMode, ShaderProperties, parse_blend

ROOT = "shaders"
FULLSCREEN_GROUPS = ("begin", "shadowcomp", "prepare", "deferred", "composite")
FLIP_GROUPS = ("begin", "prepare", "deferred", "composite")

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
    return yaml.safe_load((pack_path("engine") / ROOT / "defaults.yaml").read_text(encoding="utf-8"))


def _slot_names(group: str) -> list[str]:
    return [group] + [f"{group}{i}" for i in range(1, 100)]


def _fs_memo(fs, name: str, diags: Diagnostics, compute):
    """Memoise a per-source computation on the flattened source object, replaying its diagnostics.

    Flattened sources are reused across incremental builds (``cache.py``), so facts read from them
    are too.
    """
    store = fs.__dict__.setdefault("_memo", {})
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


def _program_facts(pb) -> dict:
    """Comment directives, per-program const directives and sampled targets of a program (cached)."""
    cached = getattr(pb, "_facts", None)
    if cached is not None:
        return cached
    from .directives import program_directives, read_comment_directives, scan_const_directives

    diags = pb._diags
    facts: dict = {"samples": set(), "derivatives": False, "discard": False}
    for stage, fs in pb.stages.items():
        g = _fs_memo(fs, "scan", diags, lambda d, fs=fs: scan("\n".join(fs.expanded)))
        facts["samples"] |= g.sampled_targets()
        if stage == "fragment":
            facts["derivatives"] = g.uses_derivatives
            facts["discard"] = g.uses_discard
    frag = pb.stages.get("fragment") or pb.stages.get("compute")
    if frag is not None:
        if "fragment" in pb.stages:
            facts["comment"] = _fs_memo(frag, "comment", diags, lambda d: read_comment_directives(frag.lines, d))
        else:
            facts["comment"] = None
        consts = _fs_memo(frag, "consts", diags, lambda d: scan_const_directives(frag.lines, frag.expanded))
        facts["consts"] = consts
        facts["program"] = _fs_memo(frag, "program", diags, lambda d: program_directives(consts, d))
    else:
        facts["comment"] = None
        facts["consts"] = []
        facts["program"] = {"mipmap": [], "work_groups": None, "work_groups_render": None}
    pb._facts = facts
    return facts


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
    from .directives import DirectiveState, apply_const_directives

    defaults = load_defaults()
    plan = Plan()
    entries: list[dict] = []  # raw pass entries before flips: {"spec": dict, "pb": ProgramBuild}

    def prog(name: str, **kw):
        pb = build_program(name, **kw)
        if pb is not None:
            pb._diags = diags
        return pb

    def computes(slot: str):
        out = build_compute(slot)
        for pb in out:
            pb._diags = diags
        return out

    def add_fullscreen(group: str) -> None:
        for name in _slot_names(group):
            for cpb in computes(name):
                entries.append({"id": cpb.key, "kind": "compute", "group": group, "pb": cpb, "slot": name})
            if group == "setup":
                continue
            pb = prog(name, use_chain=False, use_engine=False, fullscreen=True)
            if pb is not None:
                entries.append({"id": name, "kind": "fullscreen", "group": group, "pb": pb})

    def add_geometry(pass_id: str, geometry: str, stage: str, phase: str, group: str = "gbuffers") -> None:
        pb = prog(pass_id)
        if pb is None:
            diags.emit("EP260", None, f"No program for pass `{pass_id}` in any layer", notes=[])
            return
        entries.append({"id": pass_id, "kind": "geometry", "group": group, "geometry": geometry,
                        "render_stage": stage, "phase": phase, "pb": pb})

    # setup (once), shadow computes, clears, begin
    add_fullscreen("setup")
    for cpb in computes("shadow"):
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
    for cpb in computes("final"):
        entries.append({"id": cpb.key, "kind": "compute", "group": "final", "pb": cpb, "slot": "final"})
    final_pb = prog("final", fullscreen=True)
    if final_pb is not None:
        entries.append({"id": "final", "kind": "fullscreen", "group": "final", "pb": final_pb})
    else:
        diags.emit("EP260", None, "No program for pass `final` in any layer")

    # What is sampled anywhere decides the shadow pass and the depth snapshots.
    sampled: set[str] = set()
    for e in entries:
        if "pb" in e:
            sampled |= _program_facts(e["pb"])["samples"]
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
            pb = prog(pid)
            if pb is None:
                continue
            shadow_entries.append({"id": pid, "kind": "geometry", "group": "shadow", "geometry": geometry,
                                   "render_stage": stage, "phase": "shadow", "pb": pb})
        for e in shadow_entries:
            if "pb" in e:
                sampled |= _program_facts(e["pb"])["samples"]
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
        apply_const_directives(state, _program_facts(pb)["consts"], diags)

    # Build pass specs.
    for e in entries:
        spec = _pass_spec(e, props, rules, diags)
        e["spec"] = spec
    _schedule_flips(entries, props)
    plan.passes = [e["spec"] for e in entries]
    plan.targets = _plan_targets(entries, state, defaults, props, sampled, shadow_enabled, diags)
    plan.shadow = _shadow_settings(state, defaults, shadow_enabled)
    plan.settings = _pack_settings(state, defaults, props)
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


def _pass_spec(e: dict, props: ShaderProperties, rules: FallbackRules, diags: Diagnostics) -> dict:
    kind = e["kind"]
    spec: dict = {"id": e["id"], "kind": kind, "group": e["group"]}
    if kind == "clear":
        return spec
    if kind == "copy":
        spec["copy"] = e["copy"]
        return spec
    pb = e["pb"]
    facts = _program_facts(pb)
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


def _schedule_flips(entries: list[dict], props: ShaderProperties) -> None:
    """Compute read/write sides of every pass (IRIS-FORMAT.md §8.3)."""
    flipped: set[int] = set()
    after: dict[str, set[int]] = {}
    shadow_flipped: set[int] = set()
    groups_seen: set[str] = set()

    def side(i: int, fl: set[int]) -> str:
        return "alt" if i in fl else "main"

    # State after each group, for geometry passes. Walk fullscreen groups first.
    for e in entries:
        g = e["group"]
        if e["kind"] not in ("fullscreen", "compute") or g not in FLIP_GROUPS + ("final",):
            continue
        if g in FLIP_GROUPS and g not in groups_seen:
            groups_seen.add(g)
            for i, v in sorted(props.flips.get(f"{g}_pre", {}).items()):
                if v:
                    flipped ^= {i}
        spec = e["spec"]
        reads = {}
        for t in spec.get("samples", []):
            if t.startswith("colortex"):
                reads[t] = side(int(t[8:]), flipped)
        spec["reads"] = dict(sorted(reads.items()))
        if e["kind"] == "fullscreen":
            for a in spec["attachments"]:
                i = int(a["target"][8:])
                a["side"] = "main" if i in flipped else "alt"
            if g != "final":
                own = props.flips.get(spec["id"], {})
                for i in spec["draw_buffers"]:
                    if own.get(i) is not False:
                        flipped ^= {i}
                for i, v in sorted(own.items()):
                    if v:
                        flipped ^= {i}
        e["_flipped_after"] = set(flipped)
        after[g] = set(flipped)
    # Groups that had no pass keep the state of the previous group.
    state_after = {}
    current: set[int] = set()
    for g in FLIP_GROUPS:
        if g in after:
            current = after[g]
        state_after[g] = set(current)
    for e in entries:
        spec = e.get("spec", {})
        if e["kind"] == "geometry":
            if e["group"] == "shadow":
                fl = state_after["begin"]
            elif e["phase"] == "translucent":
                fl = state_after["deferred"]
            else:
                fl = state_after["prepare"]
            reads = {t: side(int(t[8:]), fl) for t in spec.get("samples", []) if t.startswith("colortex")}
            spec["reads"] = dict(sorted(reads.items()))
            for a in spec["attachments"]:
                if a["target"].startswith("colortex"):
                    a["side"] = side(int(a["target"][8:]), fl)
                else:
                    a["side"] = "main"
        elif e["kind"] == "fullscreen" and e["group"] == "shadowcomp":
            for a in spec["attachments"]:
                i = int(a["target"][len("shadowcolor"):])
                a["side"] = "main" if i in shadow_flipped else "alt"
            for i in spec["draw_buffers"]:
                shadow_flipped ^= {i}
            reads = {t: side(int(t[8:]), state_after["begin"]) for t in spec.get("samples", []) if t.startswith("colortex")}
            spec["reads"] = dict(sorted(reads.items()))
        if e["kind"] in ("fullscreen", "compute", "geometry"):
            sreads = {t: side(int(t[len("shadowcolor"):]), shadow_flipped) for t in spec.get("samples", []) if t.startswith("shadowcolor")}
            if sreads and e["group"] != "shadowcomp":
                spec["reads"].update(sreads)
                spec["reads"] = dict(sorted(spec["reads"].items()))
    if entries:
        entries[-1]["_flipped_after"] = set(after.get("composite", state_after["composite"])) if "_flipped_after" not in entries[-1] else entries[-1]["_flipped_after"]


def _plan_targets(entries, state, defaults, props: ShaderProperties, sampled: set[str], shadow_enabled: bool, diags) -> dict:
    targets: dict[str, dict] = {}
    written: dict[str, list[str]] = {}
    sampled_by: dict[str, list[str]] = {}
    alt_needed: set[str] = set()
    mip: set[str] = set()
    for e in entries:
        spec = e.get("spec", {})
        for a in spec.get("attachments", []):
            written.setdefault(a["target"], []).append(spec["id"])
            if a.get("side") == "alt":
                alt_needed.add(a["target"])
        for t in spec.get("samples", []):
            sampled_by.setdefault(t, []).append(spec["id"])
        for side in spec.get("reads", {}).items():
            if side[1] == "alt":
                alt_needed.add(side[0])
        for t in spec.get("mipmaps", []):
            mip.add(t)
    has_geometry = any(e["kind"] == "geometry" and e["group"] != "shadow" for e in entries)
    names: set[str] = set(written) | set(sampled_by) | mip
    if has_geometry:
        names.add("depthtex0")
    if shadow_enabled:
        names.add("shadowtex0")
    for name in sorted(names, key=_target_sort_key):
        kind, idx = _split_target(name)
        if kind is None:
            continue
        if kind in ("shadowtex", "shadowcolor") and not shadow_enabled and not written.get(name):
            continue
        d = dict(defaults.get(kind, {}).get(idx, {}) if isinstance(defaults.get(kind), dict) else {})
        over = getattr(state, kind, {}).get(idx, {}) if hasattr(state, kind) else {}
        t: dict = {"kind": kind, "index": idx}
        if kind in ("colortex", "shadowcolor"):
            t["format"] = over.get("format", d.get("format", "RGBA8"))
            t["clear"] = bool(over.get("clear", d.get("clear", True)))
            cc = over.get("clear_color", d.get("clear_color", [0, 0, 0, 0]))
            t["clear_color"] = cc if isinstance(cc, str) else [float(x) for x in cc]
            t["mipmaps"] = name in mip
            if name in mip:
                # box (plain average), alpha (alpha-weighted), srgb (average in linear light of
                # sRGB-encoded data), alpha_srgb (both): the seed's four compute filters.
                t["mipmap_filter"] = props.mipmap_filters.get(idx, "box") if kind == "colortex" else "box"
            t["alt"] = name in alt_needed
        elif kind in ("depthtex", "shadowtex"):
            t["format"] = over.get("format", d.get("format", "DEPTH_COMPONENT24"))
        elif kind == "noisetex":
            t["format"] = "RGBA8"
        if kind == "colortex" and idx in props.buffer_size:
            t["size"] = list(props.buffer_size[idx])
        elif kind in ("colortex", "depthtex", "noisetex"):
            t["size"] = ["1.0", "1.0"] if kind != "noisetex" else None
        if kind == "noisetex":
            t.pop("size", None)
        t["written_by"] = written.get(name, [])
        t["sampled_by"] = sampled_by.get(name, [])
        targets[name] = t
    return targets


def _split_target(name: str) -> tuple[str | None, int]:
    for kind in ("colortex", "depthtex", "shadowtex", "shadowcolor"):
        if name.startswith(kind) and name[len(kind):].isdigit():
            return kind, int(name[len(kind):])
    if name == "noisetex":
        return "noisetex", 0
    if name.startswith("colorimg") and name[8:].isdigit():
        return None, 0
    return None, 0


def _target_sort_key(name: str):
    kind, idx = _split_target(name)
    return (kind or name, idx)


def _shadow_settings(state, defaults: dict, enabled: bool) -> dict:
    s = dict(defaults.get("shadow", {}))
    s.update(getattr(state, "shadow", {}) or {})
    s["enabled"] = enabled
    return dict(sorted(s.items()))


def _pack_settings(state, defaults: dict, props: ShaderProperties) -> dict:
    s = dict(defaults.get("pack", {}))
    s.update(getattr(state, "pack", {}) or {})
    out = dict(sorted(s.items()))
    out["properties"] = props.to_json()
    return out


# -- custom textures ----------------------------------------------------------------------------

_RESOURCE_KINDS = {
    "minecraft:dynamic/lightmap_1": "lightmap",
    "minecraft:dynamic/light_map_1": "lightmap",
    # The block atlas the terrain is textured from (the runtime's generated one).
    "minecraft:textures/atlas/blocks.png": "atlas",
}


def _png_size(data: bytes) -> tuple[int, int] | None:
    if len(data) >= 24 and data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR":
        return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    return None


def plan_textures(props: ShaderProperties, plan: Plan, reader, layout: PackLayout, diags: Diagnostics):
    from ..pack import PackPathError, normalize

    textures: list[dict] = []
    files: dict[str, str] = {}
    bindings = list(props.textures)
    if props.noise_texture is not None:
        bindings.append(props.noise_texture)
    for b in bindings:
        entry: dict = {"name": b.name, "stage": b.stage, "span": b.span.to_json()}
        if b.name.isdigit():
            entry["slot"] = int(b.name)
        value = b.value
        parts = value.split()
        if len(parts) >= 6:
            entry["kind"] = "raw"
            entry["raw"] = parts[1:]
            value = parts[0]
        elif ":" in value and not value.startswith("/"):
            entry["kind"] = "resource"
            entry["resource"] = value
            entry["resource_kind"] = _RESOURCE_KINDS.get(value, "unknown")
            textures.append(entry)
            continue
        else:
            entry["kind"] = "file"
        try:
            rel = normalize(value.lstrip("/"), ROOT)
            if not rel.startswith(ROOT + "/"):
                raise PackPathError(value, "parent")
        except PackPathError:
            diags.emit("EP281", b.span, f"Texture path `{value}` leaves the pack root", help="Keep textures inside `shaders/`")
            continue
        if not reader.exists(rel):
            alt = reader.case_match(rel)
            diags.emit(
                "EP280",
                b.span,
                f"Texture `{value}` does not exist (looked for `{rel}`)",
                help=f"Did you mean `{alt}`?" if alt else "Paths are relative to the pack's `shaders/` folder",
            )
            continue
        data = reader.pack.read_bytes(rel)
        # Copied under `assets/`, mirroring the pack's `shaders/` tree, so names never collide with
        # `programs/` or `manifest.json`.
        dest = "assets/" + rel[len(ROOT) + 1:]
        files[dest] = rel
        entry["path"] = dest
        entry["source"] = rel
        size = _png_size(data)
        if size:
            entry["width"], entry["height"] = size
        entry.update(_sidecar(rel, reader, layout, diags))
        textures.append(entry)
    # Scope: which passes see which texture.
    for spec in plan.passes:
        st = spec.get("texture_stage")
        if st is None:
            continue
        names = sorted({t["name"] for t in textures if t["stage"] in (st, "*")})
        if names:
            spec["textures"] = names
    textures.sort(key=lambda t: (t["stage"], t["name"]))
    return textures, files


def _sidecar(rel: str, reader, layout: PackLayout, diags: Diagnostics) -> dict:
    # Without a sidecar a PNG is sampled nearest with repeat (Iris: blur and clamp false).
    out = {"filter": "nearest", "wrap": "repeat", "mipmaps": False, "format": "RGBA8"}
    enigmeta = rel + ".enigmeta"
    mcmeta = rel + ".mcmeta"
    if reader.exists(enigmeta):
        text = reader.text(enigmeta) or ""
        try:
            data = yaml.safe_load(text) or {}
            if not isinstance(data, dict):
                raise ValueError("not a mapping")
        except (yaml.YAMLError, ValueError):
            diags.emit("EP282", Span(enigmeta, 1, 1), f"`{enigmeta}` is not a YAML/JSON mapping")
            return out
        allowed = {"filter": ("linear", "nearest"), "wrap": ("repeat", "clamp", "mirror")}
        for key, value in data.items():
            if key in allowed:
                if value not in allowed[key]:
                    diags.emit("EP282", Span(enigmeta, _line_of(text, key), 1),
                               f"`{key}` must be one of " + ", ".join(f"`{v}`" for v in allowed[key]))
                    continue
                out[key] = value
            elif key == "mipmaps":
                out["mipmaps"] = bool(value)
            elif key == "format":
                from ..core.formats import canonical_format

                canon = canonical_format(str(value))
                if canon is None:
                    diags.emit("EP282", Span(enigmeta, _line_of(text, key), 1), f"Unknown texture format `{value}`")
                else:
                    out["format"] = canon
            else:
                near = difflib.get_close_matches(str(key), ["filter", "wrap", "mipmaps", "format"], n=1)
                diags.emit("EP282", Span(enigmeta, _line_of(text, key), 1), f"Unknown key `{key}` in `{enigmeta}`",
                           help=f"Did you mean `{near[0]}`?" if near else None)
    elif reader.exists(mcmeta):
        try:
            data = json.loads(reader.text(mcmeta) or "{}").get("texture", {})
        except (ValueError, AttributeError):
            diags.emit("EP282", Span(mcmeta, 1, 1), f"`{mcmeta}` is not valid JSON")
            return out
        if data.get("blur"):
            out["filter"] = "linear"
        else:
            out["filter"] = "nearest"
        out["wrap"] = "clamp" if data.get("clamp") else "repeat"
    return out


def _line_of(text: str, key) -> int:
    for i, line in enumerate(text.splitlines(), start=1):
        if line.lstrip().startswith(str(key)) or f'"{key}"' in line:
            return i
    return 1


# -- custom images (`image.<name>`, Iris CUSTOM_IMAGES) ---------------------------------------------

MAX_IMAGES = 16


def plan_images(props: ShaderProperties, diags: Diagnostics) -> list[dict]:
    """``image.<name> = <sampler|none> <pixelFormat> <internalFormat> <pixelType> <clear> <relative> <size…>``
    entries turned into manifest image records (IRIS-FORMAT.md §1.2): the image uniform `<name>`, the
    sampler name that reads it (or none), its canonical format, whether it is cleared every frame, and
    its size: `relative` gives two screen-size factors, otherwise 1 to 3 texel counts (1D, 2D, 3D)."""
    from ..core.formats import canonical_format

    out: list[dict] = []
    for name, e in sorted(props.images.items()):
        span = e.value_span
        parts = e.value.split()
        usage = "`image.<name>` takes `<sampler|none> <pixelFormat> <internalFormat> <pixelType> <clear> <relative> <size…>`"
        if len(parts) < 7:
            diags.emit("EP249", span, usage)
            continue
        sampler, _pixel_format, internal, _pixel_type, clear, relative, *size = parts
        canon = canonical_format(internal)
        if canon is None:
            diags.emit("EP249", span, f"Unknown image format `{internal}` in `image.{name}`")
            continue
        flags = []
        for word in (clear, relative):
            if word.lower() not in ("true", "false"):
                diags.emit("EP249", span, f"`{word}` in `image.{name}` is not `true` or `false`", help=usage)
                break
            flags.append(word.lower() == "true")
        else:
            try:
                if flags[1]:
                    if len(size) != 2:
                        raise ValueError
                    dims = [float(size[0]), float(size[1])]
                    if not all(0 < d <= 16 for d in dims):
                        raise ValueError
                else:
                    if not 1 <= len(size) <= 3:
                        raise ValueError
                    dims = [int(x) for x in size]
                    if not all(1 <= d <= 16384 for d in dims):
                        raise ValueError
            except ValueError:
                what = "two screen-size factors" if flags[1] else "1 to 3 sizes in texels (1 to 16384)"
                diags.emit("EP249", span, f"`image.{name}` needs {what} after `relative`, got `{' '.join(size)}`")
                continue
            out.append({"name": name, "sampler": None if sampler.lower() == "none" else sampler, "format": canon,
                        "clear": flags[0], "relative": flags[1], "size": dims, "span": span.to_json()})
    if len(out) > MAX_IMAGES:
        extra = out[MAX_IMAGES]
        diags.emit("EP249", Span(**extra["span"]), f"At most {MAX_IMAGES} custom images; `{extra['name']}` and later ones are dropped")
        out = out[:MAX_IMAGES]
    return out


# -- shader storage buffers (`bufferObject.<index>`, Iris SSBO) -------------------------------------

#: Largest buffer a pack may ask for: a hostile pack must not take the machine's memory.
MAX_BUFFER_BYTES = 1 << 30


def plan_buffers(props: ShaderProperties, diags: Diagnostics) -> list[dict]:
    """``bufferObject.<index> = <size>`` (bytes) or ``<size> <relative> <scaleX> <scaleY>`` (bytes per
    pixel of the scaled screen) turned into manifest buffer records bound at ``binding = index``
    (IRIS-FORMAT.md §1.2). A size below 1 declares no buffer; the ``<size> <file>`` form's initial
    contents are not loaded (EP250 warning; the buffer starts zeroed like every other)."""
    out: list[dict] = []
    for index, e in sorted(props.buffer_objects.items()):
        span = e.value_span
        parts = e.value.split()
        usage = "`bufferObject.<index>` takes `<size>`, `<size> <file>` or `<size> <relative> <scaleX> <scaleY>`"
        try:
            size = int(parts[0]) if parts else 0
        except ValueError:
            diags.emit("EP250", span, f"Buffer size `{parts[0]}` is not a whole number of bytes", help=usage)
            continue
        if size < 1:
            continue
        record = {"index": index, "size": size, "relative": False, "scale": [1.0, 1.0], "span": span.to_json()}
        if len(parts) == 2:
            diags.emit("EP250", span, f"`bufferObject.{index}` starts zeroed: initial contents from `{parts[1]}` are "
                                      "not loaded by enigma-pack")
        elif len(parts) == 4:
            if parts[1].lower() not in ("true", "false"):
                diags.emit("EP250", span, f"`{parts[1]}` in `bufferObject.{index}` is not `true` or `false`", help=usage)
                continue
            try:
                scale = [float(parts[2]), float(parts[3])]
            except ValueError:
                diags.emit("EP250", span, f"`bufferObject.{index}` scales must be numbers", help=usage)
                continue
            record["relative"] = parts[1].lower() == "true"
            record["scale"] = scale
        elif len(parts) != 1:
            diags.emit("EP250", span, usage)
            continue
        if not record["relative"] and size > MAX_BUFFER_BYTES:
            diags.emit("EP250", span, f"`bufferObject.{index}` asks for {size} bytes; enigma-pack allows at most "
                                      f"{MAX_BUFFER_BYTES} (1 GiB)")
            continue
        out.append(record)
    return out
