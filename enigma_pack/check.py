"""`enigma-pack check`: a pack, a scene set and golden images turn into per-case verdicts and a report folder.

The gate runs, in order: read ``enigma-check.yaml`` beside ``shaders/`` (command-line options override
it) → lint every profile of the set through the GL driver → build every profile → render every scene
at the check size with a NaN/Inf tracer attached → compare with ``GOLDENS/<profile>/<scene>.png`` →
write ``results.json``, ``index.html`` and the case images into a staging folder that replaces the
report folder only once it is complete.

The metric is the one of ``tests/test_showcase.py``: per pixel, the largest absolute difference of the
R, G and B channels (0..255). A case passes when the mean over the image is at most
``tolerance.mean`` and the share of pixels above ``tolerance.pixel`` is at most ``tolerance.share``.
A golden is binding only on the GL renderer its sidecar (``<scene>.json``) names: drivers round and
approximate differently, so on another renderer the case is compared and reported but only warns
(RENDERER-DIFFERS).

Nothing here imports moderngl (or the runtime) until :func:`run_check` renders.
"""

from __future__ import annotations

import base64
import difflib
import html
import io
import json
import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Callable

import numpy as np
import yaml

from . import __version__
from .core.diagnostics import Diagnostic, Diagnostics, Severity, Span
from .pack import DirSource, PackPathError, PackSource, normalize, open_pack

__all__ = [
    "CONFIG_NAME",
    "DEFAULT_SIZE",
    "FAILING",
    "SCHEMA_VERSION",
    "STATUSES",
    "CaseResult",
    "CheckConfig",
    "CheckOptions",
    "CheckResult",
    "Comparison",
    "SceneRef",
    "Tolerance",
    "compare",
    "github_summary",
    "heat_map",
    "load_config",
    "pack_root",
    "run_check",
]

#: The configuration file, in the pack folder beside ``shaders/``.
CONFIG_NAME = "enigma-check.yaml"
#: Render size without ``size:`` or ``--size``.
DEFAULT_SIZE = (160, 90)
#: ``schema_version`` of ``results.json``.
SCHEMA_VERSION = 1
#: Folder name of the default selection (no profile) under the goldens and the report.
DEFAULT_PROFILE = "default"

PASS, FAIL, MISSING, NONFINITE, ERROR = "PASS", "FAIL", "MISSING", "NONFINITE", "ERROR"
RENDERER_DIFFERS, WRITTEN = "RENDERER-DIFFERS", "WRITTEN"
STATUSES = (PASS, WRITTEN, RENDERER_DIFFERS, FAIL, MISSING, NONFINITE, ERROR)
#: Statuses that fail the gate; RENDERER-DIFFERS only warns.
FAILING = frozenset({FAIL, MISSING, NONFINITE, ERROR})

METRIC = "per-pixel max over R, G, B of |Δ| in 0..255; mean over the image, and share of pixels above `pixel`"
#: Gain of the difference heat map: a difference of 32 of 255 is already full scale.
HEAT_GAIN = 8
#: Largest width of an image embedded in ``index.html`` (wider renders are downscaled there).
THUMB_MAX = 320

_TOP_KEYS = ("scenes", "profiles", "size", "goldens", "tolerance")
_TOLERANCE_KEYS = ("mean", "pixel", "share")
_UNSAFE = re.compile(r"[^A-Za-z0-9_.+-]+")


# -- records -------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Tolerance:
    """When a render matches its golden (see the module docstring for the metric).

    Attributes:
        mean: Largest allowed mean of the per-pixel difference (0..255).
        pixel: A pixel "differs" when its difference exceeds this (0..255).
        share: Largest allowed share (0..1) of differing pixels.
    """

    mean: float = 1.5
    pixel: int = 24
    share: float = 0.01

    def to_json(self) -> dict:
        return {"mean": self.mean, "pixel": self.pixel, "share": self.share}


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
        path: The file that was read, if any.
    """

    scenes: tuple[SceneRef, ...] | None = None
    profiles: tuple[str | None, ...] | None = None
    size: tuple[int, int] | None = None
    goldens: Path | None = None
    tolerance: Tolerance = field(default_factory=Tolerance)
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
    """

    scenes: tuple[str, ...] = ()
    profiles: tuple[str, ...] = ()
    size: tuple[int, int] | None = None
    goldens: Path | None = None
    update_goldens: bool = False
    report: Path = Path("check-report")
    lint: bool = True


@dataclass(frozen=True, slots=True)
class Comparison:
    """A render against its golden.

    Attributes:
        mean: Mean per-pixel difference (0..255).
        share: Share of pixels whose difference exceeds the tolerance's ``pixel``.
        max: Largest per-pixel difference.
        diff: ``(H, W)`` per-pixel difference, int16.
        ok: Within the tolerance.
    """

    mean: float
    share: float
    max: int
    diff: np.ndarray
    ok: bool


@dataclass(frozen=True, slots=True)
class CaseResult:
    """The verdict on one (profile, scene) case.

    Attributes:
        profile: Profile name, or ``default``.
        scene: Scene key.
        status: One of :data:`STATUSES`.
        message: What happened, for people.
        code: The diagnostic code explaining the status (``enigma-pack explain CODE``).
        mean: Mean per-pixel difference, when compared.
        share: Share of pixels over the tolerance, when compared.
        max: Largest per-pixel difference, when compared.
        golden_renderer: The renderer the golden's sidecar names.
        render: Report-relative path of the render PNG.
        golden: Report-relative path of the golden's copy.
        diff: Report-relative path of the difference heat map.
        golden_file: The golden in the goldens folder.
    """

    profile: str
    scene: str
    status: str
    message: str = ""
    code: str | None = None
    mean: float | None = None
    share: float | None = None
    max: int | None = None
    golden_renderer: str | None = None
    render: str | None = None
    golden: str | None = None
    diff: str | None = None
    golden_file: str | None = None

    @property
    def failed(self) -> bool:
        return self.status in FAILING

    @property
    def name(self) -> str:
        return f"{self.profile}/{self.scene}"

    def to_json(self) -> dict:
        return {
            "profile": self.profile,
            "scene": self.scene,
            "status": self.status,
            "code": self.code,
            "mean": None if self.mean is None else round(self.mean, 4),
            "share": None if self.share is None else round(self.share, 6),
            "max": self.max,
            "golden_renderer": self.golden_renderer,
            "paths": {"render": self.render, "golden": self.golden, "diff": self.diff,
                      "golden_file": self.golden_file},
            "message": self.message,
        }


@dataclass
class CheckResult:
    """Everything one run found (:func:`run_check` fills it).

    Attributes:
        pack: The pack checked.
        cases: One verdict per (profile, scene), profiles outermost.
        diagnostics: Configuration, lint, build and runtime diagnostics, deduplicated, sorted.
        renderer: ``GL_RENDERER`` of the rendering context (None without one).
        gl_version: Its ``GL_VERSION``.
        size: Render size.
        goldens: The goldens folder.
        tolerance: The tolerance used.
        update_goldens: Whether goldens were rewritten.
        lint: ``ran``, ``profiles``, ``errors``, ``warnings`` of the lint step.
        report: The report folder once written, else None.
        config: The configuration file read, if any.
    """

    pack: Path
    cases: list[CaseResult] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    renderer: str | None = None
    gl_version: str | None = None
    size: tuple[int, int] = DEFAULT_SIZE
    goldens: Path | None = None
    tolerance: Tolerance = field(default_factory=Tolerance)
    update_goldens: bool = False
    lint: dict = field(default_factory=lambda: {"ran": False, "profiles": [], "errors": 0, "warnings": 0})
    report: Path | None = None
    config: Path | None = None

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity is Severity.ERROR]

    @property
    def failed(self) -> list[CaseResult]:
        return [c for c in self.cases if c.failed]

    @property
    def warned(self) -> list[CaseResult]:
        return [c for c in self.cases if c.status == RENDERER_DIFFERS]

    @property
    def ok(self) -> bool:
        """True when no case failed and no error was reported (warnings allowed)."""
        return not self.failed and not self.errors

    def totals(self) -> dict:
        by_status = {s: sum(1 for c in self.cases if c.status == s) for s in STATUSES}
        return {"cases": len(self.cases), "failed": len(self.failed), "warnings": len(self.warned),
                "passed": len(self.cases) - len(self.failed), "by_status": by_status}

    def to_json(self) -> dict:
        """The content of ``results.json`` (schema version :data:`SCHEMA_VERSION`)."""
        return {
            "schema_version": SCHEMA_VERSION,
            "tool": f"enigma-pack {__version__}",
            "pack": str(self.pack),
            "config": str(self.config) if self.config else None,
            "ok": self.ok,
            "renderer": self.renderer,
            "gl_version": self.gl_version,
            "size": list(self.size),
            "goldens": str(self.goldens) if self.goldens else None,
            "update_goldens": self.update_goldens,
            "metric": METRIC,
            "tolerance": self.tolerance.to_json(),
            "totals": self.totals(),
            "lint": dict(self.lint),
            "cases": [c.to_json() for c in self.cases],
            "diagnostics": [d.to_json() for d in self.diagnostics],
        }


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


def _source(pack: Path) -> PackSource | None:
    """The pack as a confined tree rooted beside ``shaders/`` (configuration and scene files)."""
    pack = Path(pack)
    try:
        return DirSource(pack_root(pack)) if pack.is_dir() else open_pack(pack)
    except Exception:  # noqa: BLE001 - an unopenable pack is reported by lint and build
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


class _ConfigReader:
    """Walks the YAML node tree so every problem has the file and line it is on."""

    def __init__(self, label: str, source: PackSource | None, loader, diags: Diagnostics) -> None:
        self.label = label
        self.source = source
        self.loader = loader
        self.diags = diags

    def value(self, node):
        return self.loader.construct_object(node, deep=True)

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
            from .cli_render import parse_size

            try:
                return parse_size(value)
            except ValueError as exc:
                self.wrong(node, f"`size` {exc}")
                return None
        if (isinstance(value, list) and len(value) == 2
                and all(isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= 8192 for v in value)):
            return int(value[0]), int(value[1])
        self.wrong(node, "`size` must be `[width, height]` in pixels (1..8192 each) or `WxH`",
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

    def tolerance(self, node) -> Tolerance:
        if isinstance(node, yaml.ScalarNode) and self.value(node) is None:
            return Tolerance()
        keys = self.mapping(node, _TOLERANCE_KEYS, "tolerance")
        values = {}
        limits = {"mean": (0.0, 255.0, False), "pixel": (0, 255, True), "share": (0.0, 1.0, False)}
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
    source = _source(pack)
    if source is None:
        return CheckConfig()
    try:
        text = source.read_text(CONFIG_NAME)
    except (PackPathError, OSError):
        return CheckConfig()
    path = pack_root(pack) / CONFIG_NAME if pack.is_dir() else pack / CONFIG_NAME
    loader = yaml.SafeLoader(text)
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
            path=path,
        )
    finally:
        loader.dispose()


def _cli_scenes(specs: tuple[str, ...]) -> tuple[SceneRef, ...]:
    out = []
    for spec in specs:
        if _is_file_spec(spec):
            out.append(SceneRef(Path(spec).stem, spec, file=Path(spec)))
        else:
            out.append(SceneRef(spec, spec))
    return tuple(out)


def _unique_scenes(scenes: tuple[SceneRef, ...], diags: Diagnostics) -> tuple[SceneRef, ...]:
    seen: dict[str, SceneRef] = {}
    for ref in scenes:
        if ref.key in seen:
            diags.emit("EP505", ref.span,
                       f"Scenes `{seen[ref.key].spec}` and `{ref.spec}` share the golden name `{ref.key}`",
                       help="List each scene once and give scene files distinct names")
            continue
        seen[ref.key] = ref
    return tuple(seen.values())


# -- images --------------------------------------------------------------------------------------


def compare(golden: np.ndarray, image: np.ndarray, tolerance: Tolerance = Tolerance()) -> Comparison:
    """Compare two ``(H, W, 3)`` uint8 images of the same size.

    Examples:
        >>> a = np.zeros((2, 2, 3), np.uint8); b = a.copy(); b[0, 0] = (0, 30, 10)
        >>> c = compare(a, b); (c.mean, c.share, c.max, c.ok)
        (7.5, 0.25, 30, False)
    """
    diff = np.abs(golden[..., :3].astype(np.int16) - image[..., :3].astype(np.int16)).max(axis=2)
    mean = float(diff.mean()) if diff.size else 0.0
    share = float((diff > tolerance.pixel).mean()) if diff.size else 0.0
    return Comparison(mean, share, int(diff.max()) if diff.size else 0, diff,
                      mean <= tolerance.mean and share <= tolerance.share)


def heat_map(diff: np.ndarray, gain: int = HEAT_GAIN) -> np.ndarray:
    """An ``(H, W, 3)`` uint8 heat map of a per-pixel difference: black where equal, then red,
    yellow and white as the amplified difference grows; every non-zero difference is visible.

    Examples:
        >>> heat_map(np.array([[0, 1, 255]]))[0].tolist()
        [[0, 0, 0], [24, 0, 0], [255, 255, 255]]
    """
    t = np.clip(diff.astype(np.float64) * gain, 0.0, 255.0) / 255.0
    rgb = np.stack([np.clip(3.0 * t, 0, 1), np.clip(3.0 * t - 1.0, 0, 1), np.clip(3.0 * t - 2.0, 0, 1)], axis=-1)
    out = (rgb * 255.0 + 0.5).astype(np.uint8)
    # Rounding must not hide a difference of 1: such pixels get at least the first red step.
    out[(diff > 0) & ~out.any(axis=-1)] = (1, 0, 0)
    return out


def _read_png(path: Path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as img:
        return np.asarray(img.convert("RGB"))


def _write_png(image: np.ndarray, path: Path) -> None:
    from enigma_runtime.capture import write_png

    write_png(image, path)


def _write_text_atomic(path: Path, text: str) -> None:
    from enigma_runtime.capture import write_atomic

    write_atomic(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def _safe(name: str) -> str:
    return _UNSAFE.sub("_", name).strip("._") or "_"


def _metrics_text(c: Comparison, tol: Tolerance) -> str:
    return (f"mean |Δ| {c.mean:.2f} (limit {tol.mean:g}), {c.share:.2%} of pixels over {tol.pixel} "
            f"(limit {tol.share:.2%}), max {c.max}")


def _first_line(text: str) -> str:
    return next((ln.strip() for ln in str(text).splitlines() if ln.strip()), "")


# -- running -------------------------------------------------------------------------------------

Progress = Callable[[str, int, int, str], None]


@dataclass
class _Run:
    """State shared by the steps of one :func:`run_check`."""

    pack: Path
    options: CheckOptions
    result: CheckResult
    diags: Diagnostics
    staging: Path | None
    progress: Progress | None
    ctx: object | None = None
    lint_spans: set = field(default_factory=set)


def _refusal(report: Path, pack: Path) -> str | None:
    """Why ``report`` must not be replaced, or None: the swap deletes the old folder, so it must be
    an earlier report (or empty), and neither hold the current folder nor the pack."""
    if not report.exists():
        return None
    if not report.is_dir():
        return f"`{report}` is a file"
    real = Path(os.path.realpath(report))
    for inside, what in ((Path.cwd(), "the current folder"), (Path(os.path.realpath(pack)), "the pack")):
        if inside == real or real in inside.parents:
            return f"`{report}` holds {what}"
    if any(report.iterdir()) and not (report / "results.json").is_file():
        return f"`{report}` exists and is not a check report (no `results.json`)"
    return None


def _staging_dir(report: Path, pack: Path, diags: Diagnostics) -> Path | None:
    refusal = _refusal(report, pack)
    if refusal is not None:
        diags.emit("EP515", None, f"Refusing to replace the report folder: {refusal}",
                   help="Pass a new or earlier report folder to `--report`")
        return None
    try:
        parent = report.absolute().parent
        parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{report.name}.new-", dir=parent))
        # mkdtemp makes the folder 0700; the report is an ordinary folder (0777 & ~umask).
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o777 & ~umask)
        return staging
    except OSError as exc:
        diags.emit("EP515", None, f"Cannot write the report `{report}`: {getattr(exc, 'strerror', None) or exc}",
                   help="Pass a writable folder to `--report`")
        return None


def _swap_in(staging: Path, report: Path) -> None:
    """Replace ``report`` by the complete ``staging`` folder: the old folder is renamed aside first
    and deleted only once the new one is in place (restored if the swap fails)."""
    report = report.absolute()
    old = None
    if report.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{report.name}.old-", dir=report.parent))
        os.rmdir(old)
        os.rename(report, old)
    try:
        os.rename(staging, report)
    except OSError:
        if old is not None:
            os.rename(old, report)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _load_scenes(run: _Run, refs: tuple[SceneRef, ...], source: PackSource | None) -> dict:
    """Scene key -> Scene, or -> (code, message) when it cannot be loaded (reported once here)."""
    from enigma_runtime.scene import SceneError, load_scene, parse_scene

    def problem(exc) -> tuple[str, Span | None]:
        message = str(exc)
        where = exc.path or "<scene>"
        if exc.line is not None:
            where += f":{exc.line}" + (f":{exc.column}" if exc.column is not None else "")
        if message.startswith(where + ": "):
            message = message[len(where) + 2:]
        span = Span(exc.path, exc.line or 1, exc.column or 1) if exc.path else None
        return message, span

    out: dict = {}
    for ref in refs:
        try:
            if ref.pack_path is not None:
                if source is None or not source.is_file(ref.pack_path):
                    raise FileNotFoundError(ref.pack_path)
                text = source.read_text(ref.pack_path)
                out[ref.key] = parse_scene(text, path=ref.pack_path, default_name=ref.key)
            elif ref.file is not None:
                if not ref.file.is_file():
                    raise FileNotFoundError(str(ref.file))
                out[ref.key] = load_scene(ref.file)
            else:
                out[ref.key] = load_scene(ref.spec)
        except FileNotFoundError:
            where = "in the pack" if ref.pack_path is not None else "on disk"
            msg = f"Scene file `{ref.spec}` not found {where}"
            run.diags.emit("EP504", ref.span, msg,
                           help="Name a scene YAML file relative to the pack folder" if ref.pack_path else None)
            out[ref.key] = ("EP504", msg)
        except PackPathError as exc:
            msg = f"Scene file `{ref.spec}` cannot be read: {exc}"
            run.diags.emit("EP503" if exc.reason == "symlink" else "EP504", ref.span, msg)
            out[ref.key] = ("EP504", msg)
        except SceneError as exc:
            message, span = problem(exc)
            if ref.pack_path is None and ref.file is None:
                # An unknown built-in name: the configuration line (or the option) is the place.
                msg = f"Scene `{ref.spec}`: {message}"
                run.diags.emit("EP504", ref.span, msg)
                out[ref.key] = ("EP504", msg)
            else:
                msg = f"Scene `{ref.spec}` cannot be loaded: {message}"
                run.diags.emit("EP439", span or ref.span, msg)
                out[ref.key] = ("EP439", msg)
    return out


def _lint(run: _Run, profiles: tuple[str | None, ...]) -> None:
    from .lint.run import LintOptions, lint_pack
    from .resolve.resolver import Selection

    counts = {"ran": True, "profiles": [p or DEFAULT_PROFILE for p in profiles], "errors": 0, "warnings": 0}
    seen: set = set()
    for prof in profiles:
        def progress(what: str, i: int, n: int, _label=prof or DEFAULT_PROFILE) -> None:
            if run.progress:
                run.progress("lint", i, n, f"lint {_label}: {what}")

        lint_result = lint_pack(run.pack, LintOptions(selection=Selection(profile=prof)), progress)
        for d in lint_result.diagnostics:
            key = (d.code, d.span, d.message)
            if key in seen:
                continue
            seen.add(key)
            if d.severity is Severity.ERROR:
                counts["errors"] += 1
                if d.span is not None:
                    run.lint_spans.add((d.span.path, d.span.line))
            elif d.severity is Severity.WARNING:
                counts["warnings"] += 1
        run.diags.extend(lint_result.diagnostics)
    run.result.lint = counts


def _add_runtime_diagnostics(run: _Run, diags) -> None:
    """Runtime diagnostics, minus compile errors lint already reported at the same line."""
    for d in diags:
        if (run.result.lint["ran"] and d.code in ("EP431", "EP432") and d.span is not None
                and (d.span.path, d.span.line) in run.lint_spans):
            continue
        run.diags.add(d)


def _open_context(run: _Run) -> None:
    from enigma_runtime.context import ContextError, create_context

    try:
        run.ctx = create_context()
    except ContextError as exc:
        run.diags.emit("EP430", None, str(exc), help="Install `libegl1` and `libgl1-mesa-dri`")
        return
    info = run.ctx.info
    run.result.renderer = str(info.get("GL_RENDERER", "")) or None
    run.result.gl_version = str(info.get("GL_VERSION", "")) or None


def _render(run: _Run, manifest: dict, root: Path, scene, size: tuple[int, int]):
    """Render one frame with a fresh pipeline (so a case never depends on the cases before it).

    Returns:
        ``(rgb image or None, EP444 message or None, error message or None, compile failure?)``.
    """
    from enigma_runtime.debug import FiniteChecker, render_frames
    from enigma_runtime.pipeline import Pipeline, PipelineError, ProgramError

    from .cli_render import _error_diagnostics

    rdiags = Diagnostics()
    pipeline = None
    try:
        pipeline = Pipeline.from_manifest(manifest, root, run.ctx, size, diagnostics=rdiags)
        checker = FiniteChecker()
        image = render_frames(pipeline, scene, 1, observers=[checker])
    except PipelineError as exc:
        found = _error_diagnostics(exc)
        _add_runtime_diagnostics(run, rdiags)
        _add_runtime_diagnostics(run, found)
        first = found[0] if found else None
        where = f" at {first.span}" if first is not None and first.span is not None else ""
        what = first.message if first is not None else str(exc)
        return None, None, f"The pipeline did not run{where}: {_first_line(what)}", isinstance(exc, ProgramError)
    finally:
        if pipeline is not None:
            pipeline.release()
    _add_runtime_diagnostics(run, rdiags)
    nonfinite = None
    if checker.finding is not None:
        nonfinite = next((d.message for d in rdiags if d.code == "EP444"),
                         f"Pass `{checker.finding.pass_id}` wrote non-finite values into `{checker.finding.target}`")
    return np.ascontiguousarray(image[..., :3]), nonfinite, None, False


def _sidecar(path: Path) -> dict | None:
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return info if isinstance(info, dict) and isinstance(info.get("renderer"), str) else None


def _judge(run: _Run, profile: str | None, ref: SceneRef, image: np.ndarray, nonfinite: str | None) -> CaseResult:
    """Compare one render with its golden (or record it), writing the case's report images."""
    res = run.result
    label, key = _safe(profile or DEFAULT_PROFILE), _safe(ref.key)
    tol = res.tolerance
    png = res.goldens / label / f"{key}.png"
    meta = png.with_suffix(".json")
    rel = f"{label}/{key}"
    paths: dict = {"golden_file": str(png)}

    def stage(name: str, write) -> str | None:
        if run.staging is None:
            return None
        target = run.staging / f"{rel}.{name}.png"
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            write(target)
        except OSError as exc:
            run.diags.emit("EP515", None, f"Cannot write the report image `{rel}.{name}.png`: {exc.strerror or exc}")
            return None
        return f"{rel}.{name}.png"

    def case(status: str, code: str | None, message: str, cmp: Comparison | None = None, **extra) -> CaseResult:
        metrics = {"mean": cmp.mean, "share": cmp.share, "max": cmp.max} if cmp is not None else {}
        return CaseResult(profile or DEFAULT_PROFILE, ref.key, status, message, code, **metrics, **paths, **extra)

    paths["render"] = stage("render", lambda p: _write_png(image, p))
    golden = None
    unreadable = None
    if png.is_file():
        try:
            golden = _read_png(png)
        except Exception as exc:  # noqa: BLE001 - Pillow raises many types for a corrupt file
            unreadable = f"Golden `{png}` cannot be read: {_first_line(exc) or type(exc).__name__}"
    info = _sidecar(meta) if golden is not None else None
    cmp = None
    if golden is not None:
        paths["golden"] = stage("golden", lambda p: shutil.copyfile(png, p))
        if golden.shape == image.shape:
            cmp = compare(golden, image, tol)
            paths["diff"] = stage("diff", lambda p: _write_png(heat_map(cmp.diff), p))
    golden_renderer = info.get("renderer") if info else None

    if nonfinite is not None:
        return case(NONFINITE, "EP444", nonfinite, cmp, golden_renderer=golden_renderer)
    if run.options.update_goldens:
        h, w = image.shape[:2]
        sidecar = {"renderer": res.renderer, "gl_version": res.gl_version, "size": [w, h],
                   "profile": profile or DEFAULT_PROFILE, "scene": ref.key, "metric": METRIC,
                   "tolerance": tol.to_json(), "tool": f"enigma-pack {__version__}"}
        try:
            _write_png(image, png)
            _write_text_atomic(meta, json.dumps(sidecar, indent=2) + "\n")
        except OSError as exc:
            return case(ERROR, "EP514", f"Cannot write the golden `{png}`: {exc.strerror or exc}", cmp)
        if cmp is not None:
            before = "unchanged" if cmp.max == 0 else f"replaced one with {_metrics_text(cmp, tol)}"
        elif golden is not None:
            gh, gw = golden.shape[:2]
            before = f"replaced one of {gw}x{gh}"
        else:
            before = "new"
        return case(WRITTEN, "EP517", f"Golden written ({before})", cmp, golden_renderer=res.renderer)
    if unreadable is not None:
        return case(ERROR, "EP513", unreadable)
    if golden is None:
        return case(MISSING, "EP509", f"No golden `{png}`; review the render, then run with `--update-goldens`")
    if cmp is None:
        gh, gw = golden.shape[:2]
        h, w = image.shape[:2]
        return case(FAIL, "EP511", f"Golden is {gw}x{gh}, render is {w}x{h}; render at {gw}x{gh} "
                    f"(`size:` or `--size`) or re-record with `--update-goldens`", golden_renderer=golden_renderer)
    if info is None:
        run.diags.emit("EP516", None, f"Golden `{png}` has no readable sidecar `{meta.name}`; compared as if "
                       "recorded on this renderer", help="Re-record the golden with `--update-goldens`")
    if golden_renderer is not None and res.renderer is not None and golden_renderer != res.renderer:
        verdict = "within tolerance" if cmp.ok else "beyond tolerance"
        return case(RENDERER_DIFFERS, "EP512",
                    f"Golden recorded on `{golden_renderer}`, rendering on `{res.renderer}`: {verdict}, "
                    f"{_metrics_text(cmp, tol)}; only a warning, pixels differ across drivers",
                    cmp, golden_renderer=golden_renderer)
    if cmp.ok:
        return case(PASS, None, _metrics_text(cmp, tol), cmp, golden_renderer=golden_renderer)
    return case(FAIL, "EP510", f"Differs from the golden: {_metrics_text(cmp, tol)}", cmp,
                golden_renderer=golden_renderer)


def _check_profile(run: _Run, profile: str | None, refs: tuple[SceneRef, ...], scenes: dict, done: list[int],
                   total: int) -> None:
    from .build import build_pack
    from .manifest.build import load
    from .resolve.resolver import Selection

    res = run.result
    label = profile or DEFAULT_PROFILE

    def tick(ref: SceneRef) -> None:
        done[0] += 1
        if run.progress:
            run.progress("cases", done[0], total, f"{label}/{ref.key}")

    with tempfile.TemporaryDirectory(prefix="enigma-check-") as tmp:
        out = Path(tmp) / "build"
        build = build_pack(run.pack, out, Selection(profile=profile))
        run.diags.extend(build.diagnostics)
        broken = None
        if not build.ok:
            n = len(build.errors)
            first = build.errors[0]
            broken = ("EP507", f"The pack does not build with profile `{label}`: {n} error{'s' if n != 1 else ''}, "
                               f"first {first.concise()}")
        elif run.ctx is None:
            broken = ("EP508", "No OpenGL context to render with")
        manifest = None if broken else load(out)
        for ref in refs:
            scene = scenes[ref.key]
            if broken is None and isinstance(scene, tuple):
                res.cases.append(CaseResult(label, ref.key, ERROR, scene[1], scene[0]))
            elif broken is not None:
                res.cases.append(CaseResult(label, ref.key, ERROR, broken[1], broken[0]))
            else:
                image, nonfinite, error, compile_failed = _render(run, manifest, out, scene, res.size)
                if error is not None:
                    res.cases.append(CaseResult(label, ref.key, ERROR, error, "EP508"))
                    if compile_failed:
                        # Every scene of this build compiles the same programs: fail them alike.
                        broken = ("EP508", error)
                else:
                    res.cases.append(_judge(run, profile, ref, image, nonfinite))
            tick(ref)


def run_check(pack: Path, options: CheckOptions = CheckOptions(), progress: Progress | None = None) -> CheckResult:
    """Run the gate on ``pack`` and write the report; never raises for problems in the pack.

    Args:
        pack: The pack folder (or its ``shaders/`` folder, or a .zip).
        options: Command-line overrides and switches.
        progress: Called as ``progress(step, done, total, what)`` with step ``lint`` or ``cases``.

    Returns:
        The result; :attr:`CheckResult.ok` is the gate's verdict. The report folder is replaced only
        by a complete new report (an exception leaves the old one as it was).
    """
    pack = Path(pack)
    diags = Diagnostics()
    config = load_config(pack, diags)
    size = options.size or config.size or DEFAULT_SIZE
    goldens = options.goldens or config.goldens or pack_root(pack) / "goldens"
    result = CheckResult(pack=pack, size=size, goldens=goldens, tolerance=config.tolerance,
                         update_goldens=options.update_goldens, config=config.path)
    if options.profiles:
        profiles = tuple(None if p == DEFAULT_PROFILE else p for p in options.profiles)
    else:
        profiles = config.profiles or (None,)
    profiles = tuple(dict.fromkeys(profiles))
    if options.scenes:
        refs = _cli_scenes(options.scenes)
    elif config.scenes is not None:
        refs = config.scenes
        if not refs and not diags.has_errors:
            diags.emit("EP506", None, f"`scenes` in `{CONFIG_NAME}` is empty; nothing to check",
                       help="List at least one scene, or remove `scenes` to check the `default` scene")
    else:
        refs = (SceneRef("default", "default"),)
    refs = _unique_scenes(refs, diags)

    staging = _staging_dir(options.report, pack, diags)
    run = _Run(pack, options, result, diags, staging, progress)
    try:
        if not diags.has_errors:
            if options.lint:
                _lint(run, profiles)
            scenes = _load_scenes(run, refs, _source(pack))
            _open_context(run)
            done = [0]
            try:
                for prof in profiles:
                    _check_profile(run, prof, refs, scenes, done, len(profiles) * len(refs))
            finally:
                if run.ctx is not None:
                    run.ctx.release()
        result.diagnostics = diags.sorted()
        if staging is not None:
            _write_report(result, staging)
            try:
                _swap_in(staging, options.report)
            except OSError as exc:
                diags.emit("EP515", None, f"Cannot replace the report `{options.report}`: {exc.strerror or exc}",
                           help="Pass a writable folder to `--report`")
                result.diagnostics = diags.sorted()
            else:
                result.report = options.report
                staging = None
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
    return result


# -- the report ----------------------------------------------------------------------------------


def summary_line(result: CheckResult) -> str:
    """``check passed: N cases`` or ``check failed: K of N cases …`` (no markup)."""
    n = len(result.cases)
    cases = f"{n} case{'s' if n != 1 else ''}"
    warned = len(result.warned)
    warn = f", {warned} warning{'s' if warned != 1 else ''} (RENDERER-DIFFERS)" if warned else ""
    if result.ok:
        return f"check passed: {cases}{warn}"
    parts = []
    failed = result.failed
    if failed:
        counts = {s: sum(1 for c in failed if c.status == s) for s in STATUSES if s in FAILING}
        parts.append(f"{len(failed)} of {cases} failed (" + ", ".join(f"{v} {k}" for k, v in counts.items() if v) + ")")
    else:
        parts.append(f"0 of {cases} failed")
    n_err = len(result.errors)
    if n_err:
        lint = result.lint.get("errors", 0)
        what = f"{n_err} error{'s' if n_err != 1 else ''}"
        parts.append(what + (f" ({lint} from lint)" if lint else ""))
    return "check failed: " + "; ".join(parts) + warn


_CSS = """
body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#1d1d1f;background:#fafafa}
h1{font-size:20px;margin:0 0 4px} .meta{color:#555;margin-bottom:16px}
.summary{font-size:16px;font-weight:600;padding:8px 12px;border-radius:6px;display:inline-block}
.ok{background:#dff5e1;color:#15631f} .bad{background:#fde2e1;color:#8a1c17}
table{border-collapse:collapse;margin-top:16px;background:#fff}
th,td{border:1px solid #ddd;padding:6px 8px;vertical-align:top;text-align:left}
th{background:#f0f0f2} td.num{text-align:right;font-variant-numeric:tabular-nums}
.st{font-weight:700;white-space:nowrap}
.st-PASS,.st-WRITTEN{color:#15631f;background:#e7f7e9} .st-RENDERER-DIFFERS{color:#7a5300;background:#fff4d6}
.st-FAIL,.st-MISSING,.st-NONFINITE,.st-ERROR{color:#8a1c17;background:#fde2e1}
figure{display:inline-block;margin:0 6px 0 0;text-align:center;font-size:12px;color:#555}
img.thumb{width:192px;height:auto;image-rendering:pixelated;border:1px solid #ccc;display:block;background:#000}
.none{width:192px;height:108px;border:1px dashed #ccc;display:flex;align-items:center;justify-content:center}
ul.diags{font-family:ui-monospace,monospace;font-size:12px} .sev-error{color:#8a1c17} .sev-warning{color:#7a5300}
.note{background:#fff4d6;padding:8px 12px;border-radius:6px;margin-top:12px}
"""


def _data_uri(path: Path) -> str | None:
    from PIL import Image

    try:
        with Image.open(path) as img:
            if img.width > THUMB_MAX:
                img = img.convert("RGB")
                img.thumbnail((THUMB_MAX, THUMB_MAX * img.height // max(img.width, 1) + 1), Image.Resampling.BOX)
                buf = io.BytesIO()
                img.save(buf, format="PNG")
                data = buf.getvalue()
            else:
                data = path.read_bytes()
    except OSError:
        return None
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def _figure(root: Path, rel: str | None, caption: str) -> str:
    uri = _data_uri(root / rel) if rel else None
    if uri is None:
        return f'<figure><div class="none">no {html.escape(caption)}</div>{html.escape(caption)}</figure>'
    return (f'<figure><a href="{html.escape(rel)}"><img class="thumb" src="{uri}" alt="{html.escape(caption)}"></a>'
            f"{html.escape(caption)}</figure>")


def _num(value, fmt: str) -> str:
    return "–" if value is None else format(value, fmt)


def render_html(result: CheckResult, root: Path) -> str:
    """``index.html``: self-contained (images inlined as data URIs, no external assets)."""
    e = html.escape
    ok = result.ok
    rows = []
    for c in result.cases:
        golden_caption = "previous golden" if c.status == WRITTEN else "golden"
        thumbs = _figure(root, c.golden, golden_caption) + _figure(root, c.render, "render") + _figure(root, c.diff, "diff ×8")
        code = f" <code>{e(c.code)}</code>" if c.code else ""
        rows.append(
            f"<tr><td>{e(c.profile)}</td><td>{e(c.scene)}</td><td class=\"st st-{e(c.status)}\">{e(c.status)}</td>"
            f"<td class=\"num\">{_num(c.mean, '.2f')}</td><td class=\"num\">{_num(c.share, '.2%')}</td>"
            f"<td class=\"num\">{_num(c.max, 'd')}</td><td>{e(c.message)}{code}</td><td>{thumbs}</td></tr>"
        )
    diag_items = "".join(
        f"<li class=\"sev-{e(d.severity.value)}\">{e(str(d.span) if d.span else '<pack>')}: {e(d.severity.value)} "
        f"<b>{e(d.code)}</b> {e(d.message)}</li>"
        for d in result.diagnostics
    )
    lint = result.lint
    lint_line = (f"lint ({', '.join(lint.get('profiles') or [])}): {lint.get('errors', 0)} errors, "
                 f"{lint.get('warnings', 0)} warnings" if lint.get("ran") else "lint: not run (--no-lint)")
    note = ""
    if result.warned:
        note = ('<p class="note"><b>RENDERER-DIFFERS</b> cases compare against goldens recorded on another GL '
                "renderer. They are compared and their numbers shown, but they only warn: drivers round, approximate "
                "transcendental functions and hash noise differently, so pixels differ across drivers even when the "
                "pack did not change. Record goldens on the renderer CI uses to make them binding.</p>")
    tol = result.tolerance
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>enigma-pack check: {e(result.pack.name)}</title>
<style>{_CSS}</style></head><body>
<h1>enigma-pack check — {e(str(result.pack))}</h1>
<div class="meta">renderer {e(result.renderer or 'none')} · {result.size[0]}x{result.size[1]} ·
goldens {e(str(result.goldens))} · tolerance: mean ≤ {tol.mean:g}, ≤ {tol.share:.2%} of pixels over {tol.pixel}
{' · goldens updated' if result.update_goldens else ''} · {e(lint_line)}</div>
<div class="summary {'ok' if ok else 'bad'}">{e(summary_line(result))}</div>
{note}
<table><thead><tr><th>profile</th><th>scene</th><th>status</th><th>mean |Δ|</th><th>share &gt; {tol.pixel}</th>
<th>max</th><th>message</th><th>golden | render | diff</th></tr></thead>
<tbody>
{''.join(rows) or '<tr><td colspan="8">no case ran</td></tr>'}
</tbody></table>
<h2>Diagnostics ({len(result.diagnostics)})</h2>
<ul class="diags">{diag_items or '<li>none</li>'}</ul>
<p class="meta">metric: {e(METRIC)} · {e(f'enigma-pack {__version__}')}</p>
</body></html>
"""


def _write_report(result: CheckResult, staging: Path) -> None:
    (staging / "results.json").write_text(json.dumps(result.to_json(), indent=2) + "\n", encoding="utf-8")
    (staging / "index.html").write_text(render_html(result, staging), encoding="utf-8")


def github_summary(result: CheckResult) -> str:
    """A markdown table for ``$GITHUB_STEP_SUMMARY``."""
    def cell(text: str) -> str:
        return str(text).replace("|", "\\|").replace("\n", " ")

    icon = {PASS: "✅", WRITTEN: "📝", RENDERER_DIFFERS: "⚠️"}
    lines = [f"### enigma-pack check `{cell(result.pack.name)}`: {cell(summary_line(result))}", "",
             f"Renderer `{cell(result.renderer or 'none')}`, {result.size[0]}x{result.size[1]}.", "",
             f"| profile | scene | status | mean \\|Δ\\| | share > {result.tolerance.pixel} | message |",
             "|---|---|---|---:|---:|---|"]
    for c in result.cases:
        lines.append(f"| {cell(c.profile)} | {cell(c.scene)} | {icon.get(c.status, '❌')} {c.status} | "
                     f"{_num(c.mean, '.2f')} | {_num(c.share, '.2%')} | {cell(c.message)} |")
    return "\n".join(lines) + "\n\n"
