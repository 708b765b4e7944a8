"""Turn a resolved pack into the manifest (plain JSON data + flattened program texts) and write it.

The manifest is deterministic: sorted keys, stable orders, no absolute paths, no timestamps, and
``schema_version`` first. It is written atomically: the output folder is built beside the target and
swapped in only when complete, so a failed build never destroys the last good output.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

from .. import __version__
from ..core.atomic import recover_dir, replace_dir, staging_dir
from ..core.manifest import SCHEMA_VERSION, dumps, normalise

STAGE_EXT = {"vertex": "vsh", "geometry": "gsh", "fragment": "fsh", "compute": "csh", "tess_control": "tcs", "tess_eval": "tes"}


class Manifest:
    """A built manifest: its JSON data, the flattened program texts and the files to copy.

    Attributes:
        programs: Manifest-relative path -> flattened text.
        files: Other files to copy (textures): manifest-relative path -> bytes.
        text: ``dumps(data)`` when already known (a build restored from the cache): not encoded
            again, and ``data`` is parsed from it only when read.
    """

    def __init__(self, data: dict | None, programs: dict[str, str], files: dict[str, bytes],
                 text: str | None = None, counts: dict[str, int] | None = None,
                 text_file: Path | None = None) -> None:
        if data is None and text is None and text_file is None:
            raise ValueError("a manifest needs its data or its text")
        self._data = data
        self._text_file = text_file  # where the text is, read when first needed
        self.programs = programs
        self.files = files
        self.text = text
        self._counts = counts

    def counts(self) -> dict[str, int]:
        """How many passes, programs and targets (what ``build`` reports), without parsing a
        restored manifest's text when they were stored with it."""
        if self._counts is None:
            self._counts = {k: len(self.data[k]) for k in ("passes", "programs", "targets")}
        return dict(self._counts)

    @property
    def data(self) -> dict:
        if self._data is None:
            self._data = json.loads(self.to_json_text())
        return self._data

    def to_json_text(self) -> str:
        if self.text is None and self._text_file is not None:
            self.text = self._text_file.read_text(encoding="utf-8")
        return self.text if self.text is not None else dumps(self.data)


def build_manifest(resolved, read_bytes) -> Manifest:
    """``resolved`` is a :class:`enigma_pack.resolve.resolver.ResolvedPack` (duck-typed: this stage
    does not import the resolver); ``read_bytes(pack_path)`` reads files to copy (textures)."""
    # The programs (most of a large manifest: source maps) are built as plain JSON data with their
    # keys in sorted order, so only the rest goes through `normalise`'s JSON round trip.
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
                "entry": pb.entry_files.get(stage),
                "glsl_profile": fs.profile,
                "glsl_version": fs.version,
                "line_convention": "next" if (fs.version >= 330 or fs.profile == "es") else "same",
                "path": rel,
                "sha256": fs.sha256,
                "source_map": fs.source_map(),
            }
        programs_json[key] = {
            "files": list(resolved.program_files.get(key, [])),
            "resolved_from": {"layer": pb.resolution.layer, "program": pb.resolution.program},
            "stages": stages,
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
    programs = data.pop("programs")
    data = normalise(data)
    data["programs"] = programs
    data = dict(sorted(data.items()))
    files = {dest: read_bytes(src) for dest, src in sorted(resolved.texture_files.items())}
    return Manifest(data, texts, files)


def dump(manifest: Manifest, out_dir: str | os.PathLike) -> Path:
    """Write ``manifest.json``, ``programs/`` and copied files atomically into ``out_dir``."""
    out = Path(out_dir)
    parent = out.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    recover_dir(out)  # what a build killed mid-swap (or mid-write, long ago) left beside it
    tmp = staging_dir(out)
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
