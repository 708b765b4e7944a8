"""Compute the ping-pong flip schedule: which side (main/alt) of each colour target every pass reads
and writes, filled into the pass specs in place.
"""

from __future__ import annotations

from ..properties import ShaderProperties

FLIP_GROUPS = ("begin", "prepare", "deferred", "composite")


def _index(name: str, kind: str) -> int | None:
    """N of ``colortexN`` / ``shadowcolorN`` (``kind``); None for any other name, such as the
    image ``shadowcolorimg6``."""
    digits = name[len(kind):]
    return int(digits) if name.startswith(kind) and digits.isdigit() else None


def _sides(samples, kind: str, flipped: set[int]) -> dict[str, str]:
    """The side (main/alt) each sampled target of ``kind`` is read from, given the flipped indices."""
    return {t: "alt" if i in flipped else "main" for t in samples if (i := _index(t, kind)) is not None}


def schedule_flips(entries: list[dict], props: ShaderProperties) -> None:
    """Compute read/write sides of every pass."""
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
        spec["reads"] = dict(sorted(_sides(spec.get("samples", []), "colortex", flipped).items()))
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
            spec["reads"] = dict(sorted(_sides(spec.get("samples", []), "colortex", fl).items()))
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
            spec["reads"] = dict(sorted(_sides(spec.get("samples", []), "colortex", state_after["begin"]).items()))
        elif e["kind"] == "compute" and "reads" not in spec:
            # Dispatches outside the flip groups: `shadowcomp` sees the colour targets as the shadow
            # pass does (after `begin`), `setup` before any flip.
            fl = state_after["begin"] if e["group"] == "shadowcomp" else set()
            spec["reads"] = dict(sorted(_sides(spec.get("samples", []), "colortex", fl).items()))
        if e["kind"] in ("fullscreen", "compute", "geometry"):
            sreads = _sides(spec.get("samples", []), "shadowcolor", shadow_flipped)
            if sreads and e["group"] != "shadowcomp":
                spec["reads"].update(sreads)
                spec["reads"] = dict(sorted(spec["reads"].items()))
    if entries:
        entries[-1]["_flipped_after"] = set(after.get("composite", state_after["composite"])) if "_flipped_after" not in entries[-1] else entries[-1]["_flipped_after"]
