"""Load scene YAML (camera, time, weather, resolution, world settings) into :class:`Scene` records.

A scene file is a mapping; every key is optional and defaults to the built-in default scene::

    name: sunset                  # defaults to the file's stem
    camera:
      position: [64.5, 80.0, 20.5]
      yaw: 0                      # degrees; or give `look_at: [x, y, z]` instead of yaw/pitch
      pitch: 15
      fov: 70                     # vertical, degrees
      near: 0.05
      far: 256
    time_ticks: 6000              # 0 = sunrise, 6000 = noon, 12000 = sunset, 18000 = midnight
    rain: 0.0                     # 0..1
    size: [320, 180]              # or "320x180"
    world: {seed: 1, size_chunks: 8, sea_level: 62, height: 128, cloud_height: 192, tree_density: 1.0}
    cull_camera: {position: [0, 90, 0], yaw: 90}   # optional: culls terrain with `render --cull-camera`
    origin: [0, 0, 0]             # where the generated world sits: cameraPosition = camera + origin
    frame_time: 0.0               # frameTimeCounter of the first frame, seconds (Iris wraps at 3600)
    thunder: 0.0                  # thunderStrength 0..1
    options: {BLOCK_LIGHT_STRENGTH: 1e6}   # pack options this scene builds with (over the profile)

Conventions (the game's, so F3 coordinates carry over):

* World axes: +X east, +Y up, +Z south; one unit is one block; block ``(x, y, z)`` of the world array
  fills ``[x, x+1] × [y, y+1] × [z, z+1]``.
* ``yaw`` 0 looks south (+Z), 90 west (-X), 180 north (-Z), -90 east (+X); ``pitch`` 90 looks straight
  down, -90 straight up.
* **Player space** is world axes with the origin at the camera (Iris's "player space"); the meshes of
  :mod:`enigma_runtime.mesh` are built in it, so ``chunkOffset`` stays zero.
* View space is right-handed with the camera looking down -Z, +Y up.
* Matrices are numpy ``(4, 4)`` float32 arrays applied to column vectors (``m @ v``); upload the
  transpose to GL (column-major).

Bad input (YAML syntax, unknown keys, wrong types, values out of range, unknown scene names) raises
:class:`SceneError` with a one-line message naming the file and the key, never another exception.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

__all__ = [
    "Camera",
    "Scene",
    "SceneError",
    "WorldSettings",
    "builtin_scenes",
    "celestial_angle",
    "load_scene",
    "parse_scene",
    "sun_direction",
]

SCENES_DIR = Path(__file__).resolve().parent / "scenes"
DEFAULT_SCENE = "default"


class SceneError(Exception):
    """A scene could not be loaded; the message is ready to show to the user.

    Attributes:
        path: The scene file, when there is one.
        line: 1-based line of the offending YAML node, when known.
        column: 1-based column, when known.
    """

    def __init__(
        self, message: str, path: str | None = None, line: int | None = None, column: int | None = None
    ):
        where = path or "<scene>"
        if line is not None:
            where += f":{line}" + (f":{column}" if column is not None else "")
        super().__init__(f"{where}: {message}")
        self.message = message
        self.path = path
        self.line = line
        self.column = column


@dataclass(frozen=True, slots=True)
class Camera:
    """A perspective camera in world coordinates.

    Attributes:
        position: Eye position, world blocks.
        yaw: Degrees, the game's convention (0 = south/+Z, 90 = west/-X).
        pitch: Degrees, positive looks down.
        fov: Vertical field of view, degrees.
        near: Near plane distance, blocks.
        far: Far plane distance (render distance), blocks.
    """

    position: tuple[float, float, float] = (64.5, 80.0, 20.5)
    yaw: float = 0.0
    pitch: float = 0.0
    fov: float = 70.0
    near: float = 0.05
    far: float = 256.0

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the unit ``(right, up, forward)`` vectors in world space (float64).

        ``right`` comes from the yaw alone, so looking straight up or down stays well defined.
        """
        yaw, pitch = math.radians(self.yaw), math.radians(self.pitch)
        forward = np.array(
            [-math.sin(yaw) * math.cos(pitch), -math.sin(pitch), math.cos(yaw) * math.cos(pitch)]
        )
        right = np.array([-math.cos(yaw), 0.0, -math.sin(yaw)])
        up = np.cross(right, forward)
        return right, up, forward

    def look_vector(self) -> tuple[float, float, float]:
        """Unit look direction in world space (Iris's ``playerLookVector``)."""
        return tuple(float(c) for c in self.basis()[2])  # type: ignore[return-value]

    def view_matrix(self) -> np.ndarray:
        """Player space -> view space (Iris's ``gbufferModelView``): a pure rotation.

        Player space has world axes and the origin at the camera, so there is no translation; use
        :meth:`world_view_matrix` for world coordinates.

        Examples:
            >>> m = Camera(yaw=0.0, pitch=0.0).view_matrix()
            >>> [float(c) for c in m @ np.array([0.0, 0.0, 1.0, 1.0])]  # one block south = ahead
            [0.0, 0.0, -1.0, 1.0]
        """
        right, up, forward = self.basis()
        m = np.identity(4)
        m[0, :3], m[1, :3], m[2, :3] = right, up, -forward
        return m.astype(np.float32)

    def world_view_matrix(self) -> np.ndarray:
        """World space -> view space: :meth:`view_matrix` after moving the camera to the origin."""
        translate = np.identity(4)
        translate[:3, 3] = -np.asarray(self.position, dtype=np.float64)
        return (self.view_matrix().astype(np.float64) @ translate).astype(np.float32)

    def projection_matrix(self, aspect: float) -> np.ndarray:
        """View space -> OpenGL clip space (depth -1..1) for this camera's fov, near and far.

        Args:
            aspect: Width / height of the viewport.
        """
        f = 1.0 / math.tan(math.radians(self.fov) / 2.0)
        n, fa = self.near, self.far
        m = np.zeros((4, 4))
        m[0, 0] = f / aspect
        m[1, 1] = f
        m[2, 2] = (fa + n) / (n - fa)
        m[2, 3] = 2.0 * fa * n / (n - fa)
        m[3, 2] = -1.0
        return m.astype(np.float32)

    def view_projection(self, aspect: float, world: bool = False) -> np.ndarray:
        """Projection × view, for culling: player space -> clip (or world -> clip with ``world``)."""
        view = self.world_view_matrix() if world else self.view_matrix()
        proj = self.projection_matrix(aspect).astype(np.float64)
        return (proj @ view.astype(np.float64)).astype(np.float32)


@dataclass(frozen=True, slots=True)
class WorldSettings:
    """Parameters of the built-in voxel world (:func:`enigma_runtime.world.generate_world`).

    Attributes:
        seed: Noise seed; the same settings always give the same world.
        size_chunks: World width and depth in 16-block chunks.
        sea_level: Water fills air cells below this Y (the surface is at this height).
        height: World height in blocks.
        cloud_height: World Y of the cloud layer (Iris's ``cloudHeight``).
        tree_density: 0 (no trees) .. 2 (dense), 1 = default.
    """

    seed: int = 1
    size_chunks: int = 8
    sea_level: int = 62
    height: int = 128
    cloud_height: float = 192.0
    tree_density: float = 1.0


@dataclass(frozen=True, slots=True)
class Scene:
    """Everything a frame needs besides the pack.

    Attributes:
        name: Scene name (file stem unless the file names it).
        camera: The render camera.
        time_ticks: Time of day in ticks (Iris's ``worldTime`` is this modulo 24000).
        rain: Rain strength 0..1.
        size: Default output size ``(width, height)`` in pixels.
        world: World generator settings.
        cull_camera: A second camera that culls terrain regions instead of ``camera`` when asked
            (``enigma-pack render --cull-camera``), or None; its fields are ``camera``'s.
        origin: World coordinates of the generated world's corner: the uniforms see the camera at
            ``camera.position + origin`` (``extreme_far`` puts the same terrain 30,000,000 blocks
            out), while meshes stay in player space, so only the pack's use of world positions
            can tell.
        frame_time: ``frameTimeCounter`` of the first frame in seconds (Iris wraps it at 3600).
        thunder: ``thunderStrength`` 0..1.
        options: Pack options the scene is rendered with, ``(name, value)`` pairs sorted by name:
            set on top of the profile by ``render``, ``check`` and ``bench`` (an option given with
            ``-D`` still wins). ``extreme_emissive`` pushes block light far past half-float range.
    """

    name: str = DEFAULT_SCENE
    camera: Camera = field(default_factory=Camera)
    time_ticks: int = 6000
    rain: float = 0.0
    size: tuple[int, int] = (320, 180)
    world: WorldSettings = field(default_factory=WorldSettings)
    cull_camera: Camera | None = None
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    frame_time: float = 0.0
    thunder: float = 0.0
    options: tuple[tuple[str, str], ...] = ()


def celestial_angle(time_ticks: int) -> float:
    """The game's sky angle (0..1, 0 = noon) for a time of day; the day is skewed towards daylight.

    Iris's ``sunAngle`` is this plus 0.25, wrapped into 0..1.

    Examples:
        >>> celestial_angle(6000)
        0.0
        >>> round(celestial_angle(18000), 6)
        0.5
    """
    d = (time_ticks / 24000.0 - 0.25) % 1.0
    e = 0.5 - math.cos(d * math.pi) / 2.0
    return (d * 2.0 + e) / 3.0


def sun_direction(time_ticks: int, sun_path_rotation: float = 0.0) -> tuple[float, float, float]:
    """Unit direction from the camera to the sun in world space; the moon is the opposite.

    The sun rises in the east (+X), peaks straight up at noon (6000) and sets in the west;
    ``sun_path_rotation`` (degrees, the pack setting ``sunPathRotation``) tilts the path about the
    east-west axis, as Iris does.

    Examples:
        >>> [round(c, 6) for c in sun_direction(6000)]
        [0.0, 1.0, 0.0]
        >>> sun_direction(0)[0] > 0.9  # sunrise: east
        True
    """
    theta = celestial_angle(time_ticks) * 2.0 * math.pi
    phi = math.radians(sun_path_rotation)
    return (
        -math.sin(theta) + 0.0,
        math.cos(theta) * math.cos(phi),
        -math.cos(theta) * math.sin(phi) + 0.0,
    )


# ------------------------------------------------------------------------------------------------
# Loading
# ------------------------------------------------------------------------------------------------


def builtin_scenes() -> list[str]:
    """Names of the scenes shipped in ``enigma_runtime/scenes/``, sorted."""
    return sorted(p.stem for p in SCENES_DIR.glob("*.yaml"))


def load_scene(spec: str | Path | None) -> Scene:
    """Load a scene by built-in name or from a YAML file.

    Args:
        spec: ``None`` or ``"default"`` for the default scene; a name from :func:`builtin_scenes`; or
            a path to a YAML file (a name that is also an existing file's path loads the file only
            when it contains a path separator or a YAML suffix).

    Returns:
        The scene.

    Raises:
        SceneError: For an unknown name, a missing or unreadable file, or invalid contents.
    """
    if spec is None:
        spec = DEFAULT_SCENE
    text_spec = str(spec)
    looks_like_path = (
        isinstance(spec, Path)
        or any(s in text_spec for s in ("/", "\\"))
        or text_spec.endswith((".yaml", ".yml"))
    )
    if not looks_like_path:
        names = builtin_scenes()
        if text_spec in names:
            return _load_file(SCENES_DIR / f"{text_spec}.yaml", display=f"<builtin>/{text_spec}.yaml")
        if text_spec == DEFAULT_SCENE:  # a broken installation without scene files still renders
            return Scene()
        close = difflib.get_close_matches(text_spec, names, n=1)
        hint = f"; did you mean `{close[0]}`?" if close else ""
        raise SceneError(
            f"Unknown scene `{text_spec}`{hint} (built-in scenes: {', '.join(f'`{n}`' for n in names)};"
            " or pass a path to a YAML file)"
        )
    path = Path(spec)
    if not path.is_file():
        raise SceneError(f"Scene file `{path.as_posix()}` not found", path=path.as_posix())
    return _load_file(path, display=path.as_posix())


def _load_file(path: Path, display: str) -> Scene:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"Cannot read scene file: {exc}", path=display) from None
    return parse_scene(text, path=display, default_name=path.stem)


def parse_scene(text: str, path: str | None = None, default_name: str = DEFAULT_SCENE) -> Scene:
    """Parse scene YAML text.

    Args:
        text: YAML source.
        path: Name to show in messages.
        default_name: Scene name when the file does not give one.

    Raises:
        SceneError: For invalid YAML or contents.
    """
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SceneError(
            f"Invalid YAML: {problem}",
            path=path,
            line=mark.line + 1 if mark else None,
            column=mark.column + 1 if mark else None,
        ) from None
    reader = _Reader(path)
    if root is None:
        return Scene(name=default_name)
    top = reader.mapping(root, "scene", _SCENE_KEYS)
    base = Scene(name=default_name)
    camera = reader.camera(top["camera"]) if "camera" in top else base.camera
    world = reader.world(top["world"]) if "world" in top else base.world
    return Scene(
        name=reader.string(top["name"], "name") if "name" in top else base.name,
        camera=camera,
        time_ticks=(
            reader.integer(top["time_ticks"], "time_ticks") if "time_ticks" in top else base.time_ticks
        ),
        rain=reader.number(top["rain"], "rain", 0.0, 1.0) if "rain" in top else base.rain,
        size=reader.size(top["size"]) if "size" in top else base.size,
        world=world,
        cull_camera=reader.camera(top["cull_camera"], "cull_camera") if "cull_camera" in top else None,
        origin=reader.vector(top["origin"], "origin") if "origin" in top else base.origin,
        frame_time=reader.number(top["frame_time"], "frame_time", 0.0, 3600.0) if "frame_time" in top else base.frame_time,
        thunder=reader.number(top["thunder"], "thunder", 0.0, 1.0) if "thunder" in top else base.thunder,
        options=reader.options(top["options"]) if "options" in top else base.options,
    )


_SCENE_KEYS = ("name", "camera", "time_ticks", "rain", "size", "world", "cull_camera", "origin", "frame_time",
               "thunder", "options")
_CAMERA_KEYS = ("position", "yaw", "pitch", "look_at", "fov", "near", "far")
_WORLD_KEYS = tuple(f.name for f in fields(WorldSettings))
_MAX_SIZE = 8192


class _Reader:
    """Typed access to composed YAML nodes, raising :class:`SceneError` with the node's position."""

    def __init__(self, path: str | None):
        self.path = path

    def fail(self, node: yaml.Node, message: str) -> SceneError:
        mark = node.start_mark
        return SceneError(message, path=self.path, line=mark.line + 1, column=mark.column + 1)

    def mapping(self, node: yaml.Node, where: str, allowed: tuple[str, ...]) -> dict[str, yaml.Node]:
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(node, f"`{where}` must be a mapping")
        out: dict[str, yaml.Node] = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            label = key if where == "scene" else f"{where}.{key}"
            if key not in allowed:
                close = difflib.get_close_matches(str(key), allowed, n=1)
                # (No close match at the top level once raised IndexError; found by tests/test_fuzz.py.)
                suggestion = (close[0] if where == "scene" else f"{where}.{close[0]}") if close else None
                hint = f"; did you mean `{suggestion}`?" if suggestion else ""
                raise self.fail(key_node, f"Unknown key `{label}`{hint}")
            if key in out:
                raise self.fail(key_node, f"Key `{label}` is given twice")
            out[key] = value_node
        return out

    def options(self, node: yaml.Node) -> tuple[tuple[str, str], ...]:
        """``options:``: a mapping of option names to scalar values (booleans as ``true``/``false``)."""
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(node, "`options` must be a mapping of option names to values")
        out: dict[str, str] = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            if not isinstance(key, str) or not key.isidentifier():
                raise self.fail(key_node, "`options` keys must be option names")
            if key in out:
                raise self.fail(key_node, f"Option `{key}` is given twice")
            value = self.scalar(value_node, f"options.{key}", "a number, a word or true/false")
            if value is None or isinstance(value, (list, dict)):
                raise self.fail(value_node, f"`options.{key}` must be a number, a word or true/false")
            out[key] = ("true" if value else "false") if isinstance(value, bool) else str(value)
        return tuple(sorted(out.items()))

    def scalar(self, node: yaml.Node, where: str, kind: str) -> Any:
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(node, f"`{where}` must be {kind}")
        return _construct(node)

    def number(self, node: yaml.Node, where: str, lo: float | None = None, hi: float | None = None,
               open_lo: bool = False) -> float:
        v = self.scalar(node, where, "a number")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.fail(node, f"`{where}` must be a number, got `{node.value}`")
        if lo is not None and (v < lo or (open_lo and v == lo)):
            raise self.fail(node, f"`{where}` must be {'above' if open_lo else 'at least'} {lo}, got {v}")
        if hi is not None and v > hi:
            raise self.fail(node, f"`{where}` must be at most {hi}, got {v}")
        return float(v)

    def integer(self, node: yaml.Node, where: str, lo: int | None = None, hi: int | None = None) -> int:
        v = self.scalar(node, where, "an integer")
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(node, f"`{where}` must be an integer, got `{node.value}`")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise self.fail(node, f"`{where}` must be from {lo} to {hi}, got {v}")
        return v

    def string(self, node: yaml.Node, where: str) -> str:
        v = self.scalar(node, where, "a string")
        if not isinstance(v, str) or not v.strip():
            raise self.fail(node, f"`{where}` must be a non-empty string")
        return v

    def vector(self, node: yaml.Node, where: str) -> tuple[float, float, float]:
        if not isinstance(node, yaml.SequenceNode) or len(node.value) != 3:
            raise self.fail(node, f"`{where}` must be a list of three numbers `[x, y, z]`")
        return tuple(self.number(n, where) for n in node.value)  # type: ignore[return-value]

    def size(self, node: yaml.Node) -> tuple[int, int]:
        if isinstance(node, yaml.ScalarNode):
            # The raw text, not the typed value: YAML reads `0x10` as the hex integer 16.
            parts = str(node.value).lower().split("x")
            if len(parts) == 2 and all(p.strip().isdigit() for p in parts):
                w, h = (int(p) for p in parts)
            else:
                raise self.fail(
                    node, f"`size` must be `WIDTHxHEIGHT` or `[width, height]`, got `{node.value}`"
                )
        elif isinstance(node, yaml.SequenceNode) and len(node.value) == 2:
            w, h = (self.integer(n, "size") for n in node.value)
        else:
            raise self.fail(node, "`size` must be `WIDTHxHEIGHT` or `[width, height]`")
        if not (1 <= w <= _MAX_SIZE and 1 <= h <= _MAX_SIZE):
            raise self.fail(node, f"`size` must be from 1x1 to {_MAX_SIZE}x{_MAX_SIZE}, got {w}x{h}")
        return w, h

    def camera(self, node: yaml.Node, where: str = "camera") -> Camera:
        keys = self.mapping(node, where, _CAMERA_KEYS)
        base = Camera()
        position = self.vector(keys["position"], f"{where}.position") if "position" in keys else base.position
        values: dict[str, Any] = {"position": position}
        if "look_at" in keys:
            for clash in ("yaw", "pitch"):
                if clash in keys:
                    raise self.fail(keys[clash],
                                    f"`{where}.{clash}` cannot be combined with `{where}.look_at`")
            target = self.vector(keys["look_at"], f"{where}.look_at")
            d = np.subtract(target, position)
            if not np.any(d):
                raise self.fail(keys["look_at"], f"`{where}.look_at` must differ from `{where}.position`")
            # `+ 0.0` turns a negative zero into zero, so the scene prints as expected.
            values["yaw"] = math.degrees(math.atan2(-d[0], d[2])) + 0.0
            values["pitch"] = math.degrees(math.atan2(-d[1], math.hypot(d[0], d[2]))) + 0.0
        if "yaw" in keys:
            values["yaw"] = self.number(keys["yaw"], f"{where}.yaw")
        if "pitch" in keys:
            values["pitch"] = self.number(keys["pitch"], f"{where}.pitch", -90.0, 90.0)
        if "fov" in keys:
            values["fov"] = self.number(keys["fov"], f"{where}.fov", 1.0, 179.0)
        if "near" in keys:
            values["near"] = self.number(keys["near"], f"{where}.near", 0.0, None, open_lo=True)
        if "far" in keys:
            values["far"] = self.number(keys["far"], f"{where}.far", 0.0, None, open_lo=True)
        camera = replace(base, **values)
        if camera.far <= camera.near:
            raise self.fail(
                keys.get("far", node),
                f"`{where}.far` ({camera.far}) must exceed `{where}.near` ({camera.near})",
            )
        return camera

    def world(self, node: yaml.Node) -> WorldSettings:
        keys = self.mapping(node, "world", _WORLD_KEYS)
        base = WorldSettings()
        values: dict[str, Any] = {}
        if "seed" in keys:
            values["seed"] = self.integer(keys["seed"], "world.seed", -(2**63), 2**63 - 1)
        if "size_chunks" in keys:
            values["size_chunks"] = self.integer(keys["size_chunks"], "world.size_chunks", 1, 32)
        if "height" in keys:
            values["height"] = self.integer(keys["height"], "world.height", 16, 384)
        if "sea_level" in keys:
            values["sea_level"] = self.integer(keys["sea_level"], "world.sea_level", 1, 383)
        if "cloud_height" in keys:
            values["cloud_height"] = self.number(keys["cloud_height"], "world.cloud_height")
        if "tree_density" in keys:
            values["tree_density"] = self.number(keys["tree_density"], "world.tree_density", 0.0, 2.0)
        settings = replace(base, **values)
        if settings.sea_level >= settings.height - 8:
            where = keys.get("sea_level", keys.get("height", node))
            raise self.fail(
                where,
                f"`world.sea_level` ({settings.sea_level}) must be at least 8 below"
                f" `world.height` ({settings.height})",
            )
        return settings


def _construct(node: yaml.ScalarNode) -> Any:
    """The Python value of a scalar node, with the safe loader's type resolution."""
    loader = yaml.SafeLoader("")
    try:
        return loader.construct_object(node, deep=True)
    except yaml.YAMLError:
        return node.value
    finally:
        loader.dispose()
