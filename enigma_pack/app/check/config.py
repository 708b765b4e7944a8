"""``enigma-check.yaml`` and the command line turn into the check's settings: the scene set, the profiles,
the render size, the goldens folder and the tolerance, every problem a diagnostic at its file and line
(EP500-EP506).

The file sits in the pack folder beside ``shaders/``; command-line options (:class:`CheckOptions`)
override it.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

import yaml

from ...build import PACK_OPEN_ERRORS
from ...core.diagnostics import Diagnostics, Span
from ...pack import DirSource, PackPathError, PackSource, normalize, open_pack
from ..imagediff import Tolerance
from ..options import MAX_SIZE, parse_size

__all__ = [
    "CONFIG_NAME",
    "DEFAULT_PROFILE",
    "DEFAULT_SIZE",
    "DEFAULT_TIMEOUT_S",
    "NONFINITE_MODES",
    "CheckConfig",
    "CheckOptions",
    "SceneRef",
    "Tolerance",
    "cli_scenes",
    "load_config",
    "pack_root",
    "pack_source",
    "unique_scenes",
]

#: The configuration file, in the pack folder beside ``shaders/``.
CONFIG_NAME = "enigma-check.yaml"
#: Render size without ``size:`` or ``--size``.
DEFAULT_SIZE = (160, 90)
#: Folder name of the default selection (no profile) under the goldens and the report.
DEFAULT_PROFILE = "default"

_TOP_KEYS = ("scenes", "profiles", "size", "goldens", "tolerance", "timeout", "nonfinite")
#: What a NaN or Inf in a float target does to a case: ``fail`` it (NONFINITE, the default) or
#: ``warn`` (EP444 as a warning; the case is judged by its image) — for packs that write non-finite
#: values on purpose and guard their reads (sentinels past half-float range, `isnan` tests).
NONFINITE_MODES = ("fail", "warn")
#: Seconds a step of a render (the compile, each pass) may take in ``check`` unless told otherwise:
#: far above any pass of a preview-sized frame on a CPU rasteriser, far below a CI job's timeout.
DEFAULT_TIMEOUT_S = 60.0
_TOLERANCE_KEYS = ("mean", "pixel", "share", "flip")


# -- records -------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SceneRef:
    """One scene of the check set.

    Attributes:
        key: The golden's file stem (the built-in name, or the scene file's stem).
        spec: The scene as written (a built-in name or a path).
        pack_path: Pack-relative POSIX path of a scene file named by the configuration.
        file: Filesystem path of a scene file given with ``--scene``.
        span: Where the configuration names it.
    """

    key: str
    spec: str
    pack_path: str | None = None
    file: Path | None = None
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class CheckConfig:
    """``enigma-check.yaml`` as read; None where the file does not set a value.

    Attributes:
        scenes: The scene set.
        profiles: Profile names; None in the tuple is the default selection.
        size: Render size.
        goldens: Goldens folder (resolved against the pack folder).
        tolerance: Comparison tolerance.
        timeout: Seconds a render step may take (0: no limit).
        nonfinite: ``fail`` or ``warn`` (:data:`NONFINITE_MODES`).
        path: The file that was read, if any.
    """

    scenes: tuple[SceneRef, ...] | None = None
    profiles: tuple[str | None, ...] | None = None
    size: tuple[int, int] | None = None
    goldens: Path | None = None
    tolerance: Tolerance = field(default_factory=Tolerance)
    timeout: float | None = None
    nonfinite: str | None = None
    path: Path | None = None


@dataclass(frozen=True, slots=True)
class CheckOptions:
    """What the command line asked for; empty or None fields leave the configuration's value.

    Attributes:
        scenes: ``--scene`` values (names, or YAML files relative to the current folder).
        profiles: ``--profile`` values (``default`` is the default selection).
        size: ``--size``.
        goldens: ``--goldens`` folder.
        update_goldens: Rewrite the golden of every rendered case.
        report: Report folder.
        lint: Run the linter (with the driver) first.
        flip: ``--flip`` (largest mean FLIP error), overriding ``tolerance.flip``.
        shard: ``(K, N)`` from ``--shard K/N``: check only the K-th of N deterministic slices of the
            (profile, scene) cases (lint runs in shard 1 only); None: every case.
        timeout: ``--timeout``: seconds each render step (the compile, every pass) may take before
            the case fails with EP448 and the check goes on (0: no limit, rendered in-process).
        nonfinite: ``--nonfinite``: ``fail`` or ``warn`` (:data:`NONFINITE_MODES`).
    """

    scenes: tuple[str, ...] = ()
    profiles: tuple[str, ...] = ()
    size: tuple[int, int] | None = None
    goldens: Path | None = None
    update_goldens: bool = False
    report: Path = Path("check-report")
    lint: bool = True
    flip: float | None = None
    shard: tuple[int, int] | None = None
    timeout: float | None = None
    nonfinite: str | None = None


# -- the pack folder and the configuration -------------------------------------------------------


def pack_root(pack: Path) -> Path:
    """The folder relative paths of the configuration resolve against: the folder holding
    ``shaders/`` (also when ``pack`` is that ``shaders/`` folder), or a zip pack's folder."""
    pack = Path(pack)
    if pack.is_dir():
        if pack.name == "shaders" and not (pack / "shaders").is_dir():
            return pack.parent
        return pack
    return pack.parent


def pack_source(pack: Path) -> PackSource | None:
    """The pack as a confined tree rooted beside ``shaders/`` (configuration and scene files); None
    when it cannot be opened (lint and build report why)."""
    pack = Path(pack)
    try:
        return DirSource(pack_root(pack)) if pack.is_dir() else open_pack(pack)
    except PACK_OPEN_ERRORS:
        return None


def _span(label: str, node) -> Span:
    start, end = node.start_mark, node.end_mark
    return Span(label, start.line + 1, start.column + 1, end.line + 1, end.column + 1)


def _is_file_spec(spec: str) -> bool:
    # The runtime's own rule (`load_scene`): a separator or a YAML suffix makes a name a path.
    return "/" in spec or "\\" in spec or spec.endswith((".yaml", ".yml"))


def _near(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1)
    return f"; did you mean `{close[0]}`?" if close else ""


def _plain(node):
    """``node`` as plain text, lists and mappings (no tag resolution)."""
    if isinstance(node, yaml.SequenceNode):
        return [_plain(n) for n in node.value]
    if isinstance(node, yaml.MappingNode):
        return {str(_plain(k)): _plain(v) for k, v in node.value}
    return node.value


class _ConfigReader:
    """Walks the YAML node tree so every problem has the file and line it is on."""

    def __init__(self, label: str, source: PackSource | None, loader, diags: Diagnostics) -> None:
        self.label = label
        self.source = source
        self.loader = loader
        self.diags = diags

    def value(self, node):
        """The Python value of ``node``; where the safe loader has no constructor for a node's
        tag (`=` resolves to YAML 1.1's `!!value`, `!foo` is unknown) its text, so the setting's
        own check reports it at its line (found by fuzzing: a ConstructorError escaped)."""
        try:
            return self.loader.construct_object(node, deep=True)
        except yaml.YAMLError:
            return _plain(node)

    def wrong(self, node, message: str, help: str | None = None) -> None:
        self.diags.emit("EP502", _span(self.label, node), message, help=help)

    def mapping(self, node, keys: tuple[str, ...], what: str) -> dict:
        if not isinstance(node, yaml.MappingNode):
            self.wrong(node, f"`{what}` must be a mapping of {', '.join(f'`{k}`' for k in keys)}")
            return {}
        out: dict = {}
        for key_node, value_node in node.value:
            key = self.value(key_node) if isinstance(key_node, yaml.ScalarNode) else None
            if not isinstance(key, str):
                self.diags.emit("EP500", _span(self.label, key_node), f"Keys of `{what}` must be names")
                continue
            if key in out:
                self.diags.emit("EP500", _span(self.label, key_node), f"Key `{key}` appears twice in `{what}`",
                                help="Keep one of the two lines")
                continue
            if key not in keys:
                self.diags.emit("EP501", _span(self.label, key_node), f"Unknown key `{key}` in `{what}`{_near(key, keys)}",
                                notes=[f"known keys: {', '.join(f'`{k}`' for k in keys)}"])
                continue
            out[key] = value_node
        return out

    def scenes(self, node) -> tuple[SceneRef, ...] | None:
        if isinstance(node, yaml.ScalarNode) and self.value(node) is None:
            return None
        if not isinstance(node, yaml.SequenceNode):
            self.wrong(node, "`scenes` must be a list of scene names or pack-relative YAML files",
                       help="Write `scenes: [default, scenes/noon.yaml]`")
            return ()
        out = []
        for item in node.value:
            spec = self.value(item) if isinstance(item, yaml.ScalarNode) else None
            if not isinstance(spec, str) or not spec.strip():
                self.wrong(item, "A scene must be a built-in scene name or a pack-relative YAML file")
                continue
            spec = spec.strip()
            span = _span(self.label, item)
            if not _is_file_spec(spec):
                out.append(SceneRef(spec, spec, span=span))
                continue
            try:
                vpath = normalize(spec)
            except PackPathError as exc:
                why = {"parent": "climbs above the pack root", "absolute": "is absolute"}.get(exc.reason, "is malformed")
                self.diags.emit("EP503", span, f"Scene file `{spec}` {why}",
                                help="Name scene files relative to the pack folder, inside it")
                continue
            if self.source is not None and self.source.escapes_root(vpath):
                self.diags.emit("EP503", span, f"Scene file `{spec}` is a link that leads outside the pack",
                                help="Put the scene file itself into the pack")
                continue
            out.append(SceneRef(PurePosixPath(vpath).stem, spec, pack_path=vpath, span=span))
        return tuple(out)

    def profiles(self, node) -> tuple[str | None, ...] | None:
        if isinstance(node, yaml.ScalarNode) and self.value(node) is None:
            return None
        if not isinstance(node, yaml.SequenceNode):
            self.wrong(node, "`profiles` must be a list of profile names (null for the pack's default selection)",
                       help="Write `profiles: [LOW, HIGH]`")
            return None
        out: list[str | None] = []
        for item in node.value:
            name = self.value(item) if isinstance(item, yaml.ScalarNode) else ()
            if name is None:
                out.append(None)
            elif isinstance(name, str) and name.strip():
                out.append(None if name.strip() == DEFAULT_PROFILE else name.strip())
            else:
                self.wrong(item, "A profile must be a profile name (`profile.NAME` of shaders.properties) or null")
        return tuple(out) or None

    def size(self, node) -> tuple[int, int] | None:
        value = self.value(node)
        if value is None:
            return None
        if isinstance(value, str):
            try:
                return parse_size(value)
            except ValueError as exc:
                self.wrong(node, f"`size` {exc}")
                return None
        if (isinstance(value, list) and len(value) == 2
                and all(isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= MAX_SIZE for v in value)):
            return int(value[0]), int(value[1])
        self.wrong(node, f"`size` must be `[width, height]` in pixels (1..{MAX_SIZE} each) or `WxH`",
                   help="Write `size: [160, 90]`")
        return None

    def goldens(self, node, base: Path) -> Path | None:
        value = self.value(node)
        if value is None:
            return None
        if not isinstance(value, str) or not value.strip():
            self.wrong(node, "`goldens` must be a folder path, relative to the pack folder")
            return None
        return base / value.strip()

    def timeout(self, node) -> float | None:
        value = self.value(node)
        if value is None:
            return None
        if isinstance(value, (int, float)) and not isinstance(value, bool) and 0 <= value <= 86400:
            return float(value)
        self.wrong(node, "`timeout` must be seconds from 0 (no limit) to 86400",
                   help=f"Write `timeout: {DEFAULT_TIMEOUT_S:g}`")
        return None

    def nonfinite(self, node) -> str | None:
        value = self.value(node)
        if value is None:
            return None
        if isinstance(value, str) and value.strip() in NONFINITE_MODES:
            return value.strip()
        self.wrong(node, "`nonfinite` must be `fail` (a NaN or Inf fails the case) or `warn`",
                   help="Write `nonfinite: warn` for a pack that writes non-finite values on purpose")
        return None

    def tolerance(self, node) -> Tolerance:
        if isinstance(node, yaml.ScalarNode) and self.value(node) is None:
            return Tolerance()
        keys = self.mapping(node, _TOLERANCE_KEYS, "tolerance")
        values = {}
        limits = {"mean": (0.0, 255.0, False), "pixel": (0, 255, True), "share": (0.0, 1.0, False),
                  "flip": (0.0, 1.0, False)}
        for key, value_node in keys.items():
            v = self.value(value_node)
            lo, hi, whole = limits[key]
            number = isinstance(v, (int, float)) and not isinstance(v, bool) and (not whole or isinstance(v, int))
            if not number or not (lo <= v <= hi):
                kind = "a whole number" if whole else "a number"
                self.wrong(value_node, f"`tolerance.{key}` must be {kind} from {lo} to {hi}")
                continue
            values[key] = int(v) if whole else float(v)
        return Tolerance(**values)


def load_config(pack: Path, diags: Diagnostics) -> CheckConfig:
    """Read ``enigma-check.yaml`` of ``pack``; problems become EP500-EP503 diagnostics at file:line.

    Returns:
        The configuration (all None without a file; the valid parts when it has errors).
    """
    pack = Path(pack)
    source = pack_source(pack)
    if source is None:
        return CheckConfig()
    try:
        text = source.read_text(CONFIG_NAME)
    except (PackPathError, OSError):
        return CheckConfig()
    path = pack_root(pack) / CONFIG_NAME if pack.is_dir() else pack / CONFIG_NAME
    try:
        loader = yaml.SafeLoader(text)
    except yaml.YAMLError as exc:
        # The reader refuses some characters (NUL, …) before parsing anything; found by fuzzing.
        where = int(getattr(exc, "position", 0) or 0)
        line = text.count("\n", 0, where) + 1
        column = where - (text.rfind("\n", 0, where) + 1) + 1
        diags.emit("EP500", Span(CONFIG_NAME, line, column), f"Invalid YAML: {getattr(exc, 'reason', None) or exc}")
        return CheckConfig(path=path)
    try:
        try:
            root = loader.get_single_node()
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
            span = Span(CONFIG_NAME, mark.line + 1, mark.column + 1) if mark else Span(CONFIG_NAME, 1, 1)
            diags.emit("EP500", span, f"Invalid YAML: {problem}")
            return CheckConfig(path=path)
        if root is None:
            return CheckConfig(path=path)
        reader = _ConfigReader(CONFIG_NAME, source, loader, diags)
        if not isinstance(root, yaml.MappingNode):
            diags.emit("EP500", _span(CONFIG_NAME, root), f"`{CONFIG_NAME}` must be a mapping",
                       help="Write `scenes: [default]` and the other settings as top-level keys")
            return CheckConfig(path=path)
        keys = reader.mapping(root, _TOP_KEYS, CONFIG_NAME)
        return CheckConfig(
            scenes=reader.scenes(keys["scenes"]) if "scenes" in keys else None,
            profiles=reader.profiles(keys["profiles"]) if "profiles" in keys else None,
            size=reader.size(keys["size"]) if "size" in keys else None,
            goldens=reader.goldens(keys["goldens"], pack_root(pack)) if "goldens" in keys else None,
            tolerance=reader.tolerance(keys["tolerance"]) if "tolerance" in keys else Tolerance(),
            timeout=reader.timeout(keys["timeout"]) if "timeout" in keys else None,
            nonfinite=reader.nonfinite(keys["nonfinite"]) if "nonfinite" in keys else None,
            path=path,
        )
    finally:
        loader.dispose()


def cli_scenes(specs: tuple[str, ...]) -> tuple[SceneRef, ...]:
    """The ``--scene`` values as scene references (files relative to the current folder)."""
    out = []
    for spec in specs:
        if _is_file_spec(spec):
            out.append(SceneRef(Path(spec).stem, spec, file=Path(spec)))
        else:
            out.append(SceneRef(spec, spec))
    return tuple(out)


def unique_scenes(scenes: tuple[SceneRef, ...], diags: Diagnostics) -> tuple[SceneRef, ...]:
    """The scene set without a second scene of the same golden name (EP505)."""
    seen: dict[str, SceneRef] = {}
    for ref in scenes:
        if ref.key in seen:
            diags.emit("EP505", ref.span,
                       f"Scenes `{seen[ref.key].spec}` and `{ref.spec}` share the golden name `{ref.key}`",
                       help="List each scene once and give scene files distinct names")
            continue
        seen[ref.key] = ref
    return tuple(seen.values())
