"""Turn a resolved pack into the manifest (plain JSON data + flattened program texts) and write it.

The manifest is deterministic: sorted keys, stable orders, no absolute paths, no timestamps, and
``schema_version`` first. It is written atomically: the output folder is built beside the target and
swapped in only when complete, so a failed build never destroys the last good output.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..core.atomic import replace_dir
from ..core.manifest import SCHEMA_VERSION, dumps, normalise

STAGE_EXT = {"vertex": "vsh", "geometry": "gsh", "fragment": "fsh", "compute": "csh", "tess_control": "tcs", "tess_eval": "tes"}


@dataclass
class Manifest:
    data: dict
    programs: dict[str, str]  # manifest-relative path -> flattened text
    files: dict[str, bytes]  # other files to copy (textures)

    def to_json_text(self) -> str:
        return dumps(self.data)



def build_manifest(resolved, read_bytes) -> Manifest:
    """``resolved`` is a :class:`enigma_pack.resolve.resolver.ResolvedPack` (duck-typed: this stage
    does not import the resolver); ``read_bytes(pack_path)`` reads files to copy (textures)."""
    programs_json: dict = {}
    texts: dict[str, str] = {}
    for key in sorted(resolved.programs):
        pb = resolved.programs[key]
        stages = {}
        for stage in sorted(pb.stages):
            fs = pb.stages[stage]
            rel = f"programs/{key}.{STAGE_EXT[stage]}"
            texts[rel] = fs.text
            stages[stage] = {
                "path": rel,
                "entry": pb.entry_files.get(stage),
                "glsl_version": fs.version,
                "glsl_profile": fs.profile,
                "line_convention": "next" if (fs.version >= 330 or fs.profile == "es") else "same",
                "sha256": fs.sha256,
                "source_map": fs.source_map(),
            }
        programs_json[key] = {
            "resolved_from": {"layer": pb.resolution.layer, "program": pb.resolution.program},
            "stages": stages,
            "files": resolved.program_files.get(key, []),
        }
    data = {
        "schema_version": SCHEMA_VERSION,
        "generator": {"name": "enigma-pack", "version": __version__},
        "pack": {
            "name": resolved.name,
            "layout": resolved.layout,
            "include_mode": resolved.include_mode,
        },
        "selection": resolved.selection,
        "options": resolved.options,
        "passes": resolved.passes,
        "targets": resolved.targets,
        "shadow": resolved.shadow,
        "settings": resolved.settings,
        "programs": programs_json,
        "materials": resolved.materials,
        "custom_uniforms": resolved.custom_uniforms,
        "textures": resolved.textures,
        "include_graph": {
            "files": sorted(resolved.graph.nodes),
            "edges": [list(e) for e in resolved.graph.edges()],
        },
    }
    if getattr(resolved, "images", None):
        # Only packs with custom images carry the key, so other manifests stay as they were.
        data["images"] = resolved.images
    if getattr(resolved, "buffers", None):
        data["buffers"] = resolved.buffers
    data = normalise(data)
    files = {dest: read_bytes(src) for dest, src in sorted(resolved.texture_files.items())}
    return Manifest(data, texts, files)


def dump(manifest: Manifest, out_dir: str | os.PathLike) -> Path:
    """Write ``manifest.json``, ``programs/`` and copied files atomically into ``out_dir``."""
    out = Path(out_dir)
    parent = out.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=parent))
    try:
        (tmp / "manifest.json").write_text(manifest.to_json_text(), encoding="utf-8")
        for rel, text in manifest.programs.items():
            p = tmp / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text, encoding="utf-8")
        for rel, data in manifest.files.items():
            p = tmp / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
        replace_dir(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out / "manifest.json"
