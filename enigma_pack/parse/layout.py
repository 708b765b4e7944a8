"""Discover a pack's layout: which files are programs (by family, slot, stage), sub-bundles, dimensions.

Two layouts are recognised : the Enigma ShaderBundle layout (``shaders/bundle.json``,
``shaders/program/``, ``shaders/bundle/<sub>/``) and the Iris layout (programs directly in
``shaders/``, dimension folders ``world0/ world-1/ world1/``).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field

from ..core.diagnostics import Diagnostics, Span
from ..pack import PackSource
from .properties import parse_properties

ROOT = "shaders"

#: File extension → stage. Tessellation stages are recognised but only compiled when enabled.
STAGES = {
    ".vsh": "vertex",
    ".tcs": "tess_control",
    ".tes": "tess_eval",
    ".gsh": "geometry",
    ".fsh": "fragment",
    ".csh": "compute",
}
STAGE_EXT = {v: k for k, v in STAGES.items()}

#: Program arrays with 100 slots: ``name``, ``name1`` … ``name99``.
ARRAY_GROUPS = ("setup", "begin", "shadowcomp", "prepare", "deferred", "composite")
#: Single programs that may have compute passes besides the arrays.
COMPUTE_SINGLES = ("shadow", "final")

_ARRAY_RE = re.compile(r"^(setup|begin|shadowcomp|prepare|deferred|composite)([1-9][0-9]?)?$")
_COMPUTE_RE = re.compile(r"^(?P<base>.+?)(?:_(?P<letter>[a-z]))?$")


def array_slot(name: str) -> tuple[str, int] | None:
    """``composite3`` → (``composite``, 3); ``composite`` → (``composite``, 0).

    Examples:
        >>> array_slot("deferred12")
        ('deferred', 12)
        >>> array_slot("composite") , array_slot("gbuffers_water")
        (('composite', 0), None)
    """
    m = _ARRAY_RE.match(name)
    if not m:
        return None
    return m.group(1), int(m.group(2) or 0)


@dataclass
class ProgramSet:
    """The program files of one folder: ``programs[name][stage] = path``.

    ``computes[slot]`` lists (program name, path) for ``X.csh``, ``X_a.csh`` … in dispatch order.
    """

    id: str
    folder: str
    programs: dict[str, dict[str, str]] = field(default_factory=dict)
    computes: dict[str, list[tuple[str, str]]] = field(default_factory=dict)

    def names(self) -> list[str]:
        return sorted(self.programs)


@dataclass
class PackLayout:
    source: PackSource
    kind: str  # "enigma" | "iris"
    bundle: dict
    bundle_span: Span | None
    base: ProgramSet
    sub_bundles: dict[str, ProgramSet]
    dimensions: dict[str, ProgramSet]
    dimension_map: dict[str, str]  # dimension id ("minecraft:the_nether", "*") -> folder
    files: list[str]

    @property
    def root(self) -> str:
        return ROOT

    def has(self, rel: str) -> bool:
        return self.source.is_file(f"{ROOT}/{rel}")


def _scan_folder(source: PackSource, set_id: str, folder: str, known: set[str], diags: Diagnostics) -> ProgramSet:
    ps = ProgramSet(set_id, folder)
    prefix = folder + "/"
    compute_files: dict[str, str] = {}
    for f in source.files():
        if not f.startswith(prefix):
            continue
        rest = f[len(prefix):]
        if "/" in rest:
            continue
        dot = rest.rfind(".")
        if dot <= 0:
            continue
        stem, ext = rest[:dot], rest[dot:]
        stage = STAGES.get(ext)
        if stage is None:
            continue
        if stage == "compute":
            compute_files[stem] = f
            continue
        ps.programs.setdefault(stem, {})[stage] = f
        if stem not in known and array_slot(stem) is None:
            _unknown_program(stem, f, known, diags)
    # Computes of a slot: X.csh, then X_a.csh … stopping at the first missing letter (§7.2).
    bases = set()
    for stem in compute_files:
        m = _COMPUTE_RE.match(stem)
        base = m.group("base") if m and m.group("letter") else stem
        bases.add(base)
    for base in sorted(bases):
        slot = array_slot(base)
        if slot is None and base not in COMPUTE_SINGLES:
            for stem, path in compute_files.items():
                if stem == base or stem.startswith(base + "_"):
                    _unknown_program(stem, path, set(), diags, compute=True)
            continue
        entries: list[tuple[str, str]] = []
        if base in compute_files:
            entries.append((base, compute_files[base]))
        if slot and slot[0] == "setup":
            # setup computes have no letters: setup.csh, setup1.csh … are separate slots.
            if entries:
                ps.computes[base] = entries
            continue
        for letter in "abcdefghijklmnopqrstuvwxyz":
            stem = f"{base}_{letter}"
            if stem not in compute_files:
                break
            entries.append((stem, compute_files[stem]))
        for stem, path in compute_files.items():
            m = _COMPUTE_RE.match(stem)
            if m and m.group("letter") and m.group("base") == base and (stem, path) not in entries:
                diags.emit(
                    "EP263",
                    Span(path, 1, 1),
                    f"Compute program `{stem}` is never dispatched: an earlier letter is missing",
                    help="Letters run `_a`, `_b`, … without gaps; rename the files to close the gap",
                )
        if entries:
            ps.computes[base] = entries
    return ps


#: Program names other mods read from a shader pack, not Iris: (name prefix, mod). A pack ships
#: them for players who have the mod; Iris and the preview never run them (EP270, a note).
MOD_PROGRAMS = (("clrwl_", "Colorwheel"), ("physics_ocean", "Physics Mod"))


def _mod_of(stem: str) -> str | None:
    return next((mod for prefix, mod in MOD_PROGRAMS if stem.startswith(prefix)), None)


def _unknown_program(stem: str, path: str, known: set[str], diags: Diagnostics, compute: bool = False) -> None:
    import difflib

    mod = _mod_of(stem)
    if mod is not None:
        diags.emit("EP270", Span(path, 1, 1),
                   f"Program `{stem}` is for the {mod} mod: Iris does not run it, nor does the preview")
        return

    candidates = sorted(known | {f"{g}{n}" for g in ARRAY_GROUPS for n in ("", "1", "2")})
    near = difflib.get_close_matches(stem, candidates, n=1, cutoff=0.75)
    diags.emit(
        "EP262",
        Span(path, 1, 1),
        f"File name `{stem}` is not a known program and is never used",
        help=f"Did you mean `{near[0]}`?" if near else "Use a program name of the Iris table (see `enigma-pack explain EP262`)",
    )


def _dimension_properties(source: PackSource, diags: Diagnostics) -> dict[str, list[tuple[str, Span | None]]] | None:
    """``dimension.<folder>=<id> …`` → {folder: [(dimension id, span)]}; None when absent or empty."""
    path = f"{ROOT}/dimension.properties"
    if not source.is_file(path):
        return None
    entries = parse_properties(source.read_text(path, "latin-1"), path, diags)
    if not entries:
        return None
    out: dict[str, list[tuple[str, Span | None]]] = {}
    for e in entries:
        if not e.key.startswith("dimension."):
            diags.emit("EP107", e.key_span, f"Unknown key `{e.key}` in `dimension.properties`", help="Write `dimension.<folder>=<dimension id> …`")
            continue
        folder = e.key[len("dimension."):]
        for ident in e.value.split():
            if ident != "*" and ":" not in ident:
                ident = f"minecraft:{ident}"
            out.setdefault(folder, []).append((ident, e.value_span))
    return out


def discover_layout(source: PackSource, known_programs: set[str], diags: Diagnostics) -> PackLayout | None:
    files = source.files()
    if not any(f.startswith(ROOT + "/") for f in files):
        # The pack itself is the place: no file of it to point into (shown as `<pack>`).
        diags.emit(
            "EP102",
            None,
            f"`{source.name}` has no `shaders/` folder",
            help="Point at the folder that holds `shaders/` (or at `shaders/` itself)",
        )
        return None
    for name in getattr(source, "undecodable", []):
        diags.emit(
            "EP109",
            None,
            f"`{name}` has a name that is not valid UTF-8 and is left out of the pack",
            help="Rename it with plain UTF-8 characters (a program or include can only be named in UTF-8)",
        )
    for vpath, what in getattr(source, "special", []):
        diags.emit(
            "EP110",
            Span(vpath, 1, 1),
            f"`{vpath}` is {what}, not a regular file, and is left out of the pack",
            help="Replace it with the file it is named for, or remove it (enigma-pack reads only regular files)",
        )
    for vpath, target in getattr(source, "escapes", []):
        diags.emit(
            "EP103",
            Span(vpath, 1, 1),
            f"`{vpath}` points outside the pack root and is ignored",
            help="Copy the file into the pack instead of linking to it",
        )
    bundle: dict = {}
    bundle_span = None
    # Iris packs often keep shared code in a `program/` folder too, so `bundle.json` decides; without
    # it a pack is Enigma only when its programs live nowhere but `program/`.
    def has_programs(prefix: str) -> bool:
        return any(
            f.startswith(prefix) and "/" not in f[len(prefix):] and f[f.rfind("."):] in STAGES for f in files
        )

    is_enigma = source.is_file(f"{ROOT}/bundle.json") or (
        has_programs(f"{ROOT}/program/")
        and not has_programs(f"{ROOT}/")
        and not any(source.is_dir(f"{ROOT}/{w}") for w in ("world0", "world-1", "world1"))
        and not source.is_file(f"{ROOT}/dimension.properties")
    )
    if source.is_file(f"{ROOT}/bundle.json"):
        bundle_span = Span(f"{ROOT}/bundle.json", 1, 1)
        try:
            bundle = json.loads(source.read_text(f"{ROOT}/bundle.json"))
            if not isinstance(bundle, dict):
                raise ValueError("top level must be an object")
        except (ValueError, json.JSONDecodeError) as exc:
            line = getattr(exc, "lineno", 1)
            col = getattr(exc, "colno", 1)
            diags.emit("EP106", Span(f"{ROOT}/bundle.json", line, col), f"`bundle.json` is not valid JSON: {exc}")
            bundle = {}
    sub_bundles: dict[str, ProgramSet] = {}
    dimensions: dict[str, ProgramSet] = {}
    dimension_map: dict[str, str] = {}
    if is_enigma:
        base = _scan_folder(source, "program", f"{ROOT}/program", known_programs, diags)
        for sub in source.listdir(f"{ROOT}/bundle"):
            if source.is_dir(f"{ROOT}/bundle/{sub}"):
                sub_bundles[sub] = _scan_folder(source, f"bundle/{sub}", f"{ROOT}/bundle/{sub}", known_programs, diags)
        kind = "enigma"
    else:
        base = _scan_folder(source, "root", ROOT, known_programs, diags)
        mapping = _dimension_properties(source, diags)
        if mapping is None:
            # No (or an empty) dimension.properties: the conventional folders.
            mapping = {}
            for folder, dim in (("world0", "minecraft:overworld"), ("world-1", "minecraft:the_nether"), ("world1", "minecraft:the_end")):
                if source.is_dir(f"{ROOT}/{folder}"):
                    mapping.setdefault(folder, []).append((dim, None))
                    if folder == "world0":
                        mapping[folder].append(("*", None))
        for folder, dims in mapping.items():
            ps = _scan_folder(source, folder, f"{ROOT}/{folder}", known_programs, diags)
            if not (ps.programs or ps.computes):
                span = next((s for _, s in dims if s is not None), None)
                if span is not None:
                    diags.emit(
                        "EP107",
                        span,
                        f"Dimension folder `{folder}` has no programs; the base programs are used",
                        help=f"Add programs to `shaders/{folder}/` or remove the mapping",
                    )
                continue
            dimensions[folder] = ps
            for dim, _ in dims:
                dimension_map[dim] = folder
        kind = "iris"
    if not base.programs and not base.computes and not sub_bundles and not dimensions:
        settings = f"{ROOT}/shaders.properties"
        if settings in files:
            # A pack of settings alone: every pass falls through to the engine pack, the fallback
            # chain's last layer, which exists for exactly this (Iris loads such a pack too).
            diags.emit(
                "EP108",
                Span(settings, 1, 1),
                "The pack has no program files: every pass uses the engine pack's program",
                help="Add programs such as `composite.fsh` (Iris layout) or `program/composite.fsh` (Enigma layout)",
            )
        else:
            diags.emit(
                "EP102",
                None,
                "The pack has no program files",
                help="Add programs such as `composite.fsh` (Iris layout) or `program/composite.fsh` (Enigma layout)",
            )
    return PackLayout(source, kind, bundle, bundle_span, base, sub_bundles, dimensions, dimension_map, files)
