"""Plan the render targets from what the pass specs write, sample and mipmap, with formats and
clears from const directives over the engine defaults; also the shadow and pack settings.
"""

from __future__ import annotations

from ...core.vocabulary import image_target
from ..properties import ShaderProperties


def plan_targets(entries, state, defaults, props: ShaderProperties, sampled: set[str], shadow_enabled: bool, diags) -> dict:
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
            base = image_target(t)
            if base is not None:
                # `colorimgN` / `shadowcolorimgN`: the target itself, bound as an image, which the
                # pass may both load and store (a target used only through images is planned too).
                for users in (sampled_by.setdefault(base, []), written.setdefault(base, [])):
                    if spec["id"] not in users:
                        users.append(spec["id"])
                continue
            users = sampled_by.setdefault(t, [])
            if spec["id"] not in users:
                users.append(spec["id"])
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


def shadow_settings(state, defaults: dict, enabled: bool) -> dict:
    s = dict(defaults.get("shadow", {}))
    s.update(getattr(state, "shadow", {}) or {})
    s["enabled"] = enabled
    return dict(sorted(s.items()))


def pack_settings(state, defaults: dict, props: ShaderProperties) -> dict:
    s = dict(defaults.get("pack", {}))
    s.update(getattr(state, "pack", {}) or {})
    out = dict(sorted(s.items()))
    out["properties"] = props.to_json()
    return out

