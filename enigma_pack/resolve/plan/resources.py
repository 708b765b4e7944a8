"""Plan the pack's other resources from its properties: custom textures (with their files and
sampling sidecars), custom images (``image.<name>``) and shader storage buffers (``bufferObject.<i>``).
"""

from __future__ import annotations

import difflib
import json

import yaml

from ...core.diagnostics import Diagnostics, Span
from ...core.formats import canonical_format
from ...core.limits import limit, raise_hint
from ...core.lines import split_lines
from ...pack import PackPathError, normalize
from ...parse.layout import PackLayout
from ..properties import ShaderProperties
from .passes import ROOT, Plan


# -- custom textures ----------------------------------------------------------------------------

_RESOURCE_KINDS = {
    "minecraft:dynamic/lightmap_1": "lightmap",
    "minecraft:dynamic/light_map_1": "lightmap",
    # The block atlas the terrain is textured from (the runtime's generated one), and its PBR
    # variants (Iris: a `_n`/`_s` suffix names the normal and specular atlas of the resource pack;
    # the preview has none, so they are its flat normal and empty specular maps).
    "minecraft:textures/atlas/blocks.png": "atlas",
    "minecraft:textures/atlas/blocks_n.png": "atlas_normals",
    "minecraft:textures/atlas/blocks_s.png": "atlas_specular",
}


def _png_size(data: bytes) -> tuple[int, int] | None:
    if len(data) >= 24 and data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR":
        return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    return None


def plan_textures(props: ShaderProperties, plan: Plan, reader, layout: PackLayout, diags: Diagnostics):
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
        try:
            data = reader.pack.read_bytes(rel)
        except PackPathError as exc:
            diags.emit("EP104" if exc.reason == "too-large" else "EP105", b.span,
                       f"Texture `{value}` cannot be read: {exc.reason.replace('-', ' ')} {exc.detail}".rstrip(),
                       help=raise_hint(exc.limit) if exc.limit else None)
            continue
        size = _png_size(data)
        if size and size[0] * size[1] > limit("texture_pixels"):
            diags.emit("EP104", b.span, f"Texture `{value}` is {size[0]}x{size[1]} pixels, more than a texture may hold",
                       help=raise_hint("texture_pixels"))
            continue
        # Copied under `assets/`, mirroring the pack's `shaders/` tree, so names never collide with
        # `programs/` or `manifest.json`.
        dest = "assets/" + rel[len(ROOT) + 1:]
        files[dest] = rel
        entry["path"] = dest
        entry["source"] = rel
        if size:
            entry["width"], entry["height"] = size
        entry.update(_sidecar(rel, reader, layout, diags, raw=entry["kind"] == "raw"))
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


def _sidecar(rel: str, reader, layout: PackLayout, diags: Diagnostics, raw: bool = False) -> dict:
    # Iris's defaults for `texture.blur` / `texture.clamp`: false for a PNG (nearest, repeat), true
    # for a raw file (linear, clamp: lookup tables such as a precomputed atmosphere are made to be
    # interpolated); an `.mcmeta` key left out keeps its default.
    out = {"filter": "linear" if raw else "nearest", "wrap": "clamp" if raw else "repeat", "mipmaps": False,
           "format": "RGBA8"}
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
        out["filter"] = "linear" if data.get("blur", raw) else "nearest"
        out["wrap"] = "clamp" if data.get("clamp", raw) else "repeat"
    return out


def _line_of(text: str, key) -> int:
    for i, line in enumerate(split_lines(text), start=1):
        if line.lstrip().startswith(str(key)) or f'"{key}"' in line:
            return i
    return 1


# -- custom images (`image.<name>`, Iris CUSTOM_IMAGES) ---------------------------------------------

MAX_IMAGES = 16


def plan_images(props: ShaderProperties, diags: Diagnostics) -> list[dict]:
    """``image.<name> = <sampler|none> <pixelFormat> <internalFormat> <pixelType> <clear> <relative> <size…>``
    entries turned into manifest image records: the image uniform `<name>`, the
    sampler name that reads it (or none), its canonical format, whether it is cleared every frame, and
    its size: `relative` gives two screen-size factors, otherwise 1 to 3 texel counts (1D, 2D, 3D)."""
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
    pixel of the scaled screen) turned into manifest buffer records bound at ``binding = index``.
    A size below 1 declares no buffer; the ``<size> <file>`` form's initial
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
