"""Turn a scene (camera, time of day, weather) and a pass into the Iris uniform values, and upload them.

Values are computed once per frame (:func:`frame_uniforms`), overlaid per pass and per draw
(:func:`pass_uniforms`), and written by name into every program that declares them
(:class:`UniformWriter`). A program that declares a built-in name with another type gets the value
converted when the component count matches, and is reported otherwise. What the built-in scene
has no counterpart for (a player, held items, entities, thunder, biomes) is written as a fixed
placeholder (:data:`FIXED_UNIFORMS`).

Conventions: view space is right-handed with the camera at the origin looking
down -Z; ``gbufferModelView`` is the camera rotation only (player space has world axes and the
camera at its origin). A mesh's vertices are relative to its ``origin`` (a world position; the scene
meshes use the camera, so the offset is zero) and ``chunkOffset = origin - cameraPosition`` moves them
into player space, as Iris's chunk offsets do. Matrices are numpy arrays, row-major, and are
transposed on upload.

The celestial model follows vanilla Minecraft: the sky angle eases the day fraction
``d = fract(worldTime / 24000 - 0.25)`` into ``(2d + (0.5 - cos(d*pi) / 2)) / 3`` (0 at noon), the sun
turns about the east-west axis and ``sunPathRotation`` tilts that axis; ``sunAngle`` is the sky angle
shifted so that 0 is sunrise, 0.25 noon and 0.5 sunset.
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from enigma_pack.core.vocabulary import RENDER_STAGES

from .context import proc_address_loader
from .expr import EvalState, evaluate_all

__all__ = [
    "FIXED_UNIFORMS",
    "FRAME_TIME",
    "RENDER_STAGES",
    "FrameState",
    "FrameUniforms",
    "UniformWriter",
    "celestial",
    "daylight",
    "frame_uniforms",
    "pass_uniforms",
    "perspective_planes",
    "shadow_matrices",
    "sky_colors",
]

_GL_LINEAR, _GL_EXP, _GL_EXP2 = 9729, 2048, 2049
#: ``frameTime`` of a frame rendered as the game renders it: 60 frames a second.
FRAME_TIME = 1.0 / 60.0
_FRAME_COUNTER_WRAP = 720720
_CELESTIAL_DISTANCE = 100.0
_SHADOW_CAMERA_DISTANCE = 100.0

# For a mesh without an ``origin``: geometry drawn around the eye (vanilla's sky dome and celestial
# quads) is camera-relative, the rest is in world coordinates.
CAMERA_RELATIVE = frozenset({"sky", "sky_textured"})

_BLEND_ENUMS = {
    "ZERO": 0, "ONE": 1, "SRC_COLOR": 0x0300, "ONE_MINUS_SRC_COLOR": 0x0301, "SRC_ALPHA": 0x0302,
    "ONE_MINUS_SRC_ALPHA": 0x0303, "DST_ALPHA": 0x0304, "ONE_MINUS_DST_ALPHA": 0x0305,
    "DST_COLOR": 0x0306, "ONE_MINUS_DST_COLOR": 0x0307, "SRC_ALPHA_SATURATE": 0x0308,
}


# -- small matrix helpers (row-major, column vectors) ---------------------------------------------


def _rot_x(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=np.float64)


def _rot_y(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=np.float64)


def _rot_z(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=np.float64)


def _mat4(rot: np.ndarray, translation=(0.0, 0.0, 0.0)) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rot
    m[:3, 3] = translation
    return m


def translation(offset) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = offset
    return m


def _ortho(half: float, near: float, far: float) -> np.ndarray:
    m = np.eye(4)
    m[0, 0] = m[1, 1] = 1.0 / half
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


def _perspective(fov_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    f = 1.0 / math.tan(math.radians(fov_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def _inverse(m: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.inv(m)
    except np.linalg.LinAlgError:
        return np.eye(m.shape[0])


def perspective_planes(projection: np.ndarray) -> tuple[float, float] | None:
    """Near and far distances of an OpenGL perspective matrix, or None if it is not one.

    Examples:
        >>> n, f = perspective_planes(_perspective(70.0, 1.5, 0.05, 256.0))
        >>> round(n, 4), round(f, 2)
        (0.05, 256.0)
    """
    a, b = float(projection[2, 2]), float(projection[2, 3])
    if abs(float(projection[3, 2]) + 1.0) > 1e-6 or abs(a - 1.0) < 1e-9 or abs(a + 1.0) < 1e-9:
        return None
    return b / (a - 1.0), b / (a + 1.0)


# -- celestial model, sky and fog colours ---------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Celestial:
    """Sun and moon state of one moment. Directions are unit vectors in world (player) space."""

    sky_angle: float
    sun_angle: float
    shadow_angle: float
    sun: np.ndarray
    moon: np.ndarray
    shadow_light: np.ndarray
    path_axis: np.ndarray


def celestial(world_time: float, sun_path_rotation: float = 0.0) -> Celestial:
    """The sun's position in the sky at ``world_time`` ticks.

    Examples:
        >>> c = celestial(6000)                      # noon: the sun is overhead
        >>> round(c.sun_angle, 3), [round(float(x), 3) for x in c.sun]
        (0.25, [0.0, 1.0, 0.0])
        >>> c = celestial(0)                         # sunrise: the sun is low in the east (+X)
        >>> round(c.sun_angle, 3), bool(c.sun[0] > 0.9)
        (0.035, True)
        >>> round(celestial(18000).shadow_angle, 3)  # midnight: the moon casts the shadows
        0.25
    """
    d = (world_time / 24000.0 - 0.25) % 1.0
    sky = (d * 2.0 + (0.5 - math.cos(d * math.pi) / 2.0)) / 3.0
    sun_angle = sky + 0.25 if sky < 0.75 else sky - 0.75
    shadow_angle = sun_angle if sun_angle <= 0.5 else sun_angle - 0.5
    frame = _rot_y(-90.0) @ _rot_z(sun_path_rotation)
    sun = frame @ _rot_x(sky * 360.0) @ np.array([0.0, 1.0, 0.0])
    sun = np.where(np.abs(sun) < 1e-12, 0.0, sun)
    moon = -sun
    axis = frame @ np.array([1.0, 0.0, 0.0])
    return Celestial(sky, sun_angle, shadow_angle, sun, moon, sun if sun_angle <= 0.5 else moon, axis)


def daylight(sky_angle: float) -> float:
    """The vanilla daylight curve at a sky angle (0 noon .. 0.5 midnight): 1 by day, 0 at night."""
    return min(1.0, max(0.0, math.cos(sky_angle * 2.0 * math.pi) * 2.0 + 0.5))


def sky_colors(world_time: float, rain: float = 0.0) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """``(skyColor, fogColor)`` in 0..1 for a time of day and rain strength.

    A clear-day blue and a paler horizon colour, both scaled by the vanilla daylight curve, with a
    warm tint while the sun is near the horizon and a grey-out under rain. Enigma's own model, not
    a biome lookup.

    Examples:
        >>> sky, fog = sky_colors(6000)
        >>> sky[2] > sky[0] and fog[0] > sky[0]
        True
        >>> night, _ = sky_colors(18000)
        >>> max(night) < 0.1
        True
    """
    c = celestial(world_time)
    b = daylight(c.sky_angle)
    day_sky = np.array([0.47, 0.65, 1.0])
    day_fog = np.array([0.74, 0.84, 1.0])
    night = np.array([0.01, 0.012, 0.03])
    sky = night + (day_sky - night) * b
    fog = night + (day_fog - night) * (b * 0.94 + 0.06)
    # Dusk: strongest when the sun sits on the horizon (sun height ~ 0) during the transition.
    height = float(c.sun[1])
    dusk = math.exp(-(height / 0.25) ** 2) * (1.0 - abs(b - 0.5) * 1.2)
    dusk = max(0.0, min(1.0, dusk))
    fog = fog + (np.array([1.0, 0.52, 0.28]) - fog) * dusk * 0.8
    grey_sky = np.full(3, float(sky @ np.array([0.3, 0.59, 0.11])) * 0.6)
    grey_fog = np.full(3, float(fog @ np.array([0.3, 0.59, 0.11])) * 0.6)
    r = max(0.0, min(1.0, rain)) * 0.75
    sky = sky + (grey_sky - sky) * r
    fog = fog + (grey_fog - fog) * r
    return tuple(float(x) for x in np.clip(sky, 0, 1)), tuple(float(x) for x in np.clip(fog, 0, 1))


# -- shadow matrices ------------------------------------------------------------------------------


def _look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    f = target - eye
    f = f / max(np.linalg.norm(f), 1e-12)
    s = np.cross(f, up)
    if np.linalg.norm(s) < 1e-9:
        s = np.cross(f, np.array([0.0, 0.0, 1.0]))
    s = s / max(np.linalg.norm(s), 1e-12)
    u = np.cross(s, f)
    rot = np.array([s, u, -f])
    return _mat4(rot, -rot @ eye)


def shadow_matrices(camera_position, cel: Celestial, shadow: dict) -> tuple[np.ndarray, np.ndarray]:
    """``(shadowModelView, shadowProjection)``: player space seen from the shadow light.

    The shadow camera sits 100 blocks towards the light from a point of a world-aligned grid
    (``shadowIntervalSize``) near the player, so the map does not shimmer as the camera moves; the
    projection is orthographic over ``±shadowDistance`` (perspective with ``shadowMapFov``), from
    ``shadowNearPlane`` to ``shadowFarPlane``.
    """
    interval = float(shadow.get("shadowIntervalSize", 2.0) or 0.0)
    cam = np.asarray(camera_position, dtype=np.float64)
    center = -np.mod(cam, interval) if interval > 0 else np.zeros(3)
    light = cel.shadow_light / max(np.linalg.norm(cel.shadow_light), 1e-12)
    view = _look_at(center + light * _SHADOW_CAMERA_DISTANCE, center, cel.path_axis)
    near = float(shadow.get("shadowNearPlane", 0.05) or 0.05)
    far = float(shadow.get("shadowFarPlane", 256.0) or 256.0)
    if far <= near:
        far = near + 1.0
    fov = shadow.get("shadowMapFov")
    if fov:
        proj = _perspective(float(fov), 1.0, max(near, 1e-3), far)
    else:
        half = float(shadow.get("shadowDistance", 160.0) or 160.0)
        proj = _ortho(max(half, 1e-3), near, far)
    return view, proj


#: Uniforms the runtime writes as a fixed value because the built-in scene does not model what they
#: describe (a player and their status, held items, entities, thunder, biomes, the wall clock):
#: renders stay reproducible, and ``render --inputs`` lists them (:mod:`enigma_runtime.inputs`).
FIXED_UNIFORMS: Mapping[str, object] = MappingProxyType({
    # A fixed date keeps renders reproducible (Iris reads the wall clock).
    "currentDate": (2024, 6, 21),
    "currentTime": (12, 0, 0),
    "currentYearTime": (14817600, 16804800),
    "thunderStrength": 0.0,
    "biome": 1,
    "biome_category": 5,
    "biome_precipitation": 1,
    "rainfall": 0.4,
    "temperature": 0.8,
    "lightningBoltPosition": (0.0, 0.0, 0.0, 0.0),
    "blindness": 0.0,
    "darknessFactor": 0.0,
    "darknessLightFactor": 0.0,
    "nightVision": 0.0,
    "screenBrightness": 1.0,
    "playerMood": 0.0,
    "constantMood": 0.0,
    "hideGUI": True,
    "isRightHanded": True,
    "is_sneaking": False,
    "is_sprinting": False,
    "is_hurt": False,
    "is_invisible": False,
    "is_burning": False,
    "is_on_ground": True,
    "isSpectator": False,
    "currentPlayerHealth": 20.0,
    "maxPlayerHealth": 20.0,
    "currentPlayerHunger": 20.0,
    "maxPlayerHunger": 20.0,
    "currentPlayerArmor": 0.0,
    "maxPlayerArmor": 20.0,
    "currentPlayerAir": 300.0,
    "maxPlayerAir": 300.0,
    "entityColor": (0.0, 0.0, 0.0, 0.0),
    "entityId": -1,
    "blockEntityId": -1,
    "currentRenderedItemId": -1,
    "heldItemId": -1,
    "heldItemId2": -1,
    "heldBlockLightValue": 0,
    "heldBlockLightValue2": 0,
    "heldBlockLightColor": (0.0, 0.0, 0.0),
    "heldBlockLightColor2": (0.0, 0.0, 0.0),
    "currentSelectedBlockId": -1,
    "currentSelectedBlockPos": (0.0, 0.0, 0.0),
})


# -- per-frame values -----------------------------------------------------------------------------


@dataclass
class FrameState:
    """What carries over between frames: counters, previous matrices, smoothed values."""

    frame: int = 0
    #: ``frameTime`` of the frame being rendered (seconds) and the game time since the first frame
    #: (``frameTimeCounter`` is the scene's ``frame_time`` plus it).
    frame_time: float = FRAME_TIME
    elapsed: float = 0.0
    previous_model_view: np.ndarray | None = None
    previous_projection: np.ndarray | None = None
    previous_camera: np.ndarray | None = None
    wetness: float | None = None
    center_depth: float | None = None
    custom_state: object | None = None
    custom_errors_seen: set = field(default_factory=set)


@dataclass
class FrameUniforms:
    """Uniform values of one frame plus the matrices the pipeline draws with."""

    values: dict
    model_view: np.ndarray
    projection: np.ndarray
    camera_position: np.ndarray
    shadow_model_view: np.ndarray
    shadow_projection: np.ndarray
    size: tuple[int, int]
    shadow_size: tuple[int, int]


def _camera_parts(camera, aspect: float):
    view = np.asarray(camera.view_matrix(), dtype=np.float64)
    proj = np.asarray(camera.projection_matrix(aspect), dtype=np.float64)
    rot = view[:3, :3]
    # The eye is where the view matrix sends to the origin: x = -R^T t.
    eye = -rot.T @ view[:3, 3]
    if hasattr(camera, "position"):
        eye = np.asarray(camera.position, dtype=np.float64)
    return _mat4(rot), proj, eye


def _fog(far: float, eye_in_water: int, fog_color, rain: float) -> dict:
    if eye_in_water == 1:
        return {"fogMode": _GL_EXP, "fogStart": 0.0, "fogEnd": 48.0, "fogDensity": 0.05,
                "fogColor": (0.05, 0.2, 0.45)}
    if eye_in_water == 2:
        return {"fogMode": _GL_EXP, "fogStart": 0.0, "fogEnd": 2.0, "fogDensity": 2.0,
                "fogColor": (0.6, 0.1, 0.0)}
    if eye_in_water == 3:
        # Inside powder snow vanilla's fog closes in to two blocks, pale blue-grey.
        return {"fogMode": _GL_LINEAR, "fogStart": 0.0, "fogEnd": 2.0, "fogDensity": 0.5,
                "fogColor": (0.623, 0.734, 0.785)}
    # Vanilla terrain fog: linear over the last tenth of the render distance (4..64 blocks),
    # pulled in by rain.
    band = min(64.0, max(4.0, far / 10.0)) * (1.0 + 2.0 * max(0.0, min(1.0, rain)))
    return {"fogMode": _GL_LINEAR, "fogStart": max(0.0, far - band), "fogEnd": far, "fogDensity": 1.0 / max(far, 1.0),
            "fogColor": fog_color}


def _halflife_mix(previous: float | None, target: float, half_life: float, dt: float) -> float:
    if previous is None or half_life <= 0:
        return target
    k = 0.5 ** (dt / half_life)
    return target + (previous - target) * k


def frame_uniforms(scene, manifest: dict, size: tuple[int, int], state: FrameState,
                   atlas_size: tuple[int, int] = (0, 0), eye: dict | None = None) -> FrameUniforms:
    """Compute every per-frame built-in uniform for ``scene`` at ``size`` (custom ones included).

    Args:
        scene: An object with ``camera`` (``view_matrix()``, ``projection_matrix(aspect)``, optional
            ``position``/``near``/``far``), ``time_ticks`` and ``rain``; ``eye_in_water`` optional.
        manifest: The pipeline manifest (``settings``, ``shadow``, ``custom_uniforms``).
        size: Output size in pixels.
        state: Carried between frames; updated in place.
        atlas_size: Size of the block atlas (``atlasSize``).
        eye: What surrounds the eye, from the scene's world: ``isEyeInWater`` (0 air, 1 water,
            2 lava) and ``eyeBrightness`` (block, sky light × 16); air in daylight when omitted.
    """
    w, h = size
    aspect = w / max(h, 1)
    camera = scene.camera
    model_view, proj, cam_pos = _camera_parts(camera, aspect)
    planes = perspective_planes(proj)
    near = float(getattr(camera, "near", None) or (planes[0] if planes else 0.05))
    far = float(getattr(camera, "far", None) or (planes[1] if planes else 256.0))
    settings = manifest.get("settings", {}) or {}
    shadow = manifest.get("shadow", {}) or {}
    ticks = int(getattr(scene, "time_ticks", 6000))
    world_time, world_day = ticks % 24000, ticks // 24000
    rain = float(max(0.0, min(1.0, getattr(scene, "rain", 0.0) or 0.0)))
    eye = eye or {}
    eye_in_water = int(eye.get("isEyeInWater", getattr(scene, "eye_in_water", 0)) or 0)
    brightness = tuple(int(x) for x in eye.get("eyeBrightness", (0, 240)))
    cel = celestial(world_time, float(settings.get("sunPathRotation", 0.0) or 0.0))
    sky, fog_color = sky_colors(world_time, rain)
    frame = state.frame
    dt = float(state.frame_time)
    frame_time_counter = (float(getattr(scene, "frame_time", 0.0) or 0.0) + state.elapsed) % 3600.0
    state.wetness = _halflife_mix(state.wetness, rain, float(settings.get(
        "wetnessHalflife" if (state.wetness or 0.0) < rain else "drynessHalflife", 600.0) or 0.0), dt)
    # The camera in world coordinates: the scene's origin moves the world, not the meshes (they are
    # built in player space, so `camera_position` below stays the mesh space's).
    origin = np.asarray(getattr(scene, "origin", (0.0, 0.0, 0.0)) or (0.0, 0.0, 0.0), dtype=np.float64)
    world_cam = cam_pos + origin
    smv, sproj = shadow_matrices(world_cam, cel, shadow)
    res = int(shadow.get("shadowMapResolution", 1024) or 1024)
    rot = model_view[:3, :3]
    look = rot.T @ np.array([0.0, 0.0, -1.0])
    body = np.array([look[0], 0.0, look[2]])
    body = body / max(np.linalg.norm(body), 1e-9) if np.linalg.norm(body) > 1e-9 else np.array([0.0, 0.0, -1.0])
    prev_mv = state.previous_model_view if state.previous_model_view is not None else model_view
    prev_proj = state.previous_projection if state.previous_projection is not None else proj
    prev_cam = state.previous_camera if state.previous_camera is not None else world_cam
    cam_int = np.floor(world_cam)
    prev_int = np.floor(prev_cam)

    def view_dir(v):
        return tuple(float(x) for x in rot @ (v * _CELESTIAL_DISTANCE))

    values: dict = {
        "gbufferModelView": model_view,
        "gbufferModelViewInverse": _inverse(model_view),
        "gbufferPreviousModelView": prev_mv,
        "gbufferProjection": proj,
        "gbufferProjectionInverse": _inverse(proj),
        "gbufferPreviousProjection": prev_proj,
        "shadowModelView": smv,
        "shadowModelViewInverse": _inverse(smv),
        "shadowProjection": sproj,
        "shadowProjectionInverse": _inverse(sproj),
        "dhProjection": proj,
        "dhProjectionInverse": _inverse(proj),
        "dhPreviousProjection": prev_proj,
        "textureMatrix": np.eye(4),
        "near": near,
        "far": far,
        "cameraPosition": tuple(float(x) for x in world_cam),
        "previousCameraPosition": tuple(float(x) for x in prev_cam),
        "cameraPositionInt": tuple(int(x) for x in cam_int),
        "cameraPositionFract": tuple(float(x) for x in world_cam - cam_int),
        "previousCameraPositionInt": tuple(int(x) for x in prev_int),
        "previousCameraPositionFract": tuple(float(x) for x in prev_cam - prev_int),
        "eyeAltitude": float(world_cam[1]),
        "eyePosition": tuple(float(x) for x in world_cam),
        "relativeEyePosition": (0.0, 0.0, 0.0),
        "playerLookVector": tuple(float(x) for x in look),
        "playerBodyVector": tuple(float(x) for x in body),
        "firstPersonCamera": True,
        "viewWidth": float(w),
        "viewHeight": float(h),
        "aspectRatio": float(aspect),
        "iris_ScreenSize": (float(w), float(h)),
        "atlasSize": tuple(int(x) for x in atlas_size),
        "gtextureSize": tuple(int(x) for x in atlas_size),
        "worldTime": world_time,
        "worldDay": world_day,
        "moonPhase": world_day % 8,
        "frameCounter": frame % _FRAME_COUNTER_WRAP,
        "frameTime": dt,
        "frameTimeCounter": frame_time_counter,
        "cloudTime": float(ticks),
        "sunAngle": cel.sun_angle,
        "shadowAngle": cel.shadow_angle,
        "sunPosition": view_dir(cel.sun),
        "moonPosition": view_dir(cel.moon),
        "shadowLightPosition": view_dir(cel.shadow_light),
        "upPosition": view_dir(np.array([0.0, 1.0, 0.0])),
        "rainStrength": rain,
        "wetness": float(state.wetness),
        "skyColor": sky,
        "ambientLight": 0.0,
        "cloudHeight": float(getattr(getattr(scene, "world", None), "cloud_height", 192.0)),
        "bedrockLevel": -64,
        "heightLimit": 384,
        "logicalHeightLimit": 384,
        "hasCeiling": False,
        "hasSkylight": True,
        "fogShape": 0,
        "isEyeInWater": eye_in_water,
        "eyeBrightness": brightness,
        "eyeBrightnessSmooth": brightness,
        "centerDepthSmooth": float(state.center_depth if state.center_depth is not None else 1.0),
        # The End's sky flashes; the built-in world is the overworld, where they never happen.
        "endFlashIntensity": 0.0,
        "previousEndFlashIntensity": 0.0,
        "endFlashPosition": (0.0, 0.0, 0.0),
        "pi": math.pi,
        "renderStage": 0,
        "blendFunc": (0, 0, 0, 0),
        "currentColorSpace": 0,
        "dhNearPlane": near,
        "dhFarPlane": far,
        "dhRenderDistance": 0,
        "alphaTestRef": 0.0,
        "chunkOffset": (0.0, 0.0, 0.0),
    }
    values.update(FIXED_UNIFORMS)
    # Thunder is fixed at 0 unless the scene asks for a storm (`thunder:`).
    values["thunderStrength"] = float(max(0.0, min(1.0, getattr(scene, "thunder", 0.0) or 0.0)))
    values.update(_fog(far, eye_in_water, fog_color, rain))
    values.update(_custom_uniforms(manifest, values, state))
    state.previous_model_view, state.previous_projection, state.previous_camera = model_view, proj, world_cam
    return FrameUniforms(values, model_view, proj, cam_pos, smv, sproj, (w, h), (res, res))


def _expr_value(value):
    """A built-in uniform value in the expression evaluator's shape (matrices as column tuples)."""
    if isinstance(value, np.ndarray):
        if value.ndim == 2:
            return tuple(tuple(float(x) for x in value[:, c]) for c in range(value.shape[1]))
        return tuple(float(x) for x in value)
    return value


def _custom_uniforms(manifest: dict, values: dict, state: FrameState) -> dict:
    records = manifest.get("custom_uniforms") or []
    if not records:
        return {}
    if state.custom_state is None:
        state.custom_state = EvalState()
    env = {name: _expr_value(v) for name, v in values.items()}
    results = evaluate_all(records, env, state.custom_state)
    uploaded = {r["name"] for r in records if r.get("kind") == "uniform"}
    return {name: value for name, value in results.items() if name in uploaded}


# -- per-pass and per-draw values ----------------------------------------------------------------

# Iris's fullscreen projection: the 0..1 quad onto clip space, depth flattened.
_FULLSCREEN_PROJECTION = np.array(
    [[2.0, 0.0, 0.0, -1.0], [0.0, 2.0, 0.0, -1.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)


def _blend_func(spec: dict) -> tuple[int, int, int, int]:
    blend = spec.get("blend")
    if not isinstance(blend, dict):
        return (0, 0, 0, 0)
    return tuple(_BLEND_ENUMS.get(blend.get(k, "ZERO"), 0) for k in ("src", "dst", "src_alpha", "dst_alpha"))


def pass_uniforms(frame: FrameUniforms, spec: dict, origin=None) -> tuple[dict, np.ndarray | None]:
    """Per-pass (and per-draw) values overlaid on the frame values, plus the culling matrix.

    Args:
        frame: This frame's values.
        spec: The manifest pass.
        origin: World position the drawn mesh's coordinates are relative to (geometry passes);
            None: the camera for :data:`CAMERA_RELATIVE` geometry, the world origin otherwise.

    Returns:
        ``(values, world_to_clip)``: the overlay, and for geometry passes the matrix that takes the
        mesh's own coordinates to clip space (for frustum culling), else None.
    """
    kind = spec.get("kind")
    out: dict = {"blendFunc": _blend_func(spec)}
    alpha = spec.get("alpha_test")
    out["alphaTestRef"] = float(alpha.get("ref", 0.0)) if isinstance(alpha, dict) else 0.0
    stage = spec.get("render_stage")
    out["renderStage"] = RENDER_STAGES.index(stage) if stage in RENDER_STAGES else 0
    world_to_clip = None
    if kind == "geometry":
        if spec.get("group") == "shadow":
            mv, proj = frame.shadow_model_view, frame.shadow_projection
        else:
            mv, proj = frame.model_view, frame.projection
        if origin is None:
            origin = frame.camera_position if spec.get("geometry") in CAMERA_RELATIVE else np.zeros(3)
        offset = np.asarray(origin, dtype=np.float64) - frame.camera_position
        out["chunkOffset"] = tuple(float(x) for x in offset)
        world_to_clip = proj @ mv @ translation(offset)
    else:
        mv, proj = np.eye(4), _FULLSCREEN_PROJECTION
    out["modelViewMatrix"] = mv
    out["modelViewMatrixInverse"] = _inverse(mv)
    out["projectionMatrix"] = proj
    out["projectionMatrixInverse"] = _inverse(proj)
    out["normalMatrix"] = _inverse(mv[:3, :3]).T
    return out, world_to_clip


# -- upload ---------------------------------------------------------------------------------------

_NP_TYPES = {"f": np.float32, "i": np.int32, "u": np.uint32, "d": np.float64}


def _flatten(value) -> list | None:
    if isinstance(value, np.ndarray):
        # Row-major in Python, column-major in GL.
        return [float(x) for x in (value.T.ravel() if value.ndim == 2 else value.ravel())]
    if isinstance(value, (tuple, list)):
        flat: list = []
        for v in value:
            if isinstance(v, (tuple, list)):
                flat.extend(v)
            else:
                flat.append(v)
        return flat
    if isinstance(value, (bool, int, float, np.floating, np.integer)):
        return [value]
    return None


def pack_value(value, fmt: str) -> bytes | None:
    """Bytes for a uniform of moderngl format ``fmt`` (``"3f"``, ``"16f"``, ``"1i"``), or None.

    Examples:
        >>> pack_value((1, 2, 3), "3f") == np.array([1, 2, 3], np.float32).tobytes()
        True
        >>> pack_value(2.9, "1i") == np.array([2], np.int32).tobytes()
        True
        >>> pack_value((1.0, 2.0), "3f") is None
        True
    """
    if not fmt or not fmt[:-1].isdigit():
        return None
    count, kind = int(fmt[:-1]), fmt[-1]
    np_type = _NP_TYPES.get(kind)
    flat = _flatten(value)
    if np_type is None or flat is None or len(flat) != count:
        return None
    arr = np.asarray(flat, dtype=np.float64)
    if kind in "iu":
        arr = np.nan_to_num(np.trunc(arr), nan=0.0)
        info = np.iinfo(np_type)
        arr = np.clip(arr, info.min, info.max)
    return arr.astype(np_type).tobytes()


# GL type enums of sampler and image uniforms (GL 4.3 core), which take texture/image units.
_SAMPLER_TYPES = frozenset(
    list(range(0x8B5D, 0x8B65)) + list(range(0x8DC0, 0x8DC6)) + list(range(0x8DC9, 0x8DD9))
    + list(range(0x9108, 0x910E)) + list(range(0x900C, 0x9010))
)
_IMAGE_TYPES = frozenset(range(0x904C, 0x906D))


def is_sampler(uniform) -> bool:
    return getattr(uniform, "gl_type", None) in _SAMPLER_TYPES


def is_image(uniform) -> bool:
    return getattr(uniform, "gl_type", None) in _IMAGE_TYPES


class UniformWriter:
    """Writes values by name into one program, skipping unchanged values and unknown names.

    Args:
        program: A moderngl Program or ComputeShader.
        known: Names the runtime provides; a declared name outside this set stays untouched.
    """

    def __init__(self, program, known: set[str] | frozenset[str] | None = None) -> None:
        self.program = program
        self.uniforms: dict[str, object] = {}
        self.samplers: dict[str, object] = {}
        self.images: dict[str, object] = {}
        for name in program:
            member = program[name]
            if type(member).__name__ != "Uniform":
                continue
            if is_sampler(member):
                self.samplers[name] = member
            elif is_image(member):
                self.images[name] = member
            elif getattr(member, "array_length", 1) == 1 and (known is None or name in known):
                self.uniforms[name] = member
        self._last: dict[str, bytes] = {}
        self.mismatched: set[str] = set()

    def apply(self, values: dict) -> None:
        """Upload every value whose name the program declares."""
        for name, member in self.uniforms.items():
            if name not in values:
                continue
            data = pack_value(values[name], member.fmt)
            if data is None:
                self.mismatched.add(name)
                continue
            if self._last.get(name) != data:
                member.write(data)
                self._last[name] = data

    def set_unit(self, name: str, unit: int) -> None:
        member = self.samplers.get(name) or self.images.get(name)
        if member is not None:
            data = np.array([unit], np.int32).tobytes()
            if self._last.get(name) != data:
                setter = _program_uniform_1i() if name in self.images else None
                glo = getattr(self.program, "glo", None)
                if setter is not None and glo is not None:
                    # moderngl 5.13 mis-writes some image uniform types (uimage3D read back as
                    # garbage), so image units go through glProgramUniform1i itself.
                    setter(glo, member.location, unit)
                else:
                    member.write(data)
                self._last[name] = data


_UNIFORM_1I: list = []


def _program_uniform_1i():
    """``glProgramUniform1i`` (GL 4.1) through ctypes, or None where it cannot be loaded."""
    if not _UNIFORM_1I:
        loader = proc_address_loader()
        address = loader("glProgramUniform1i") if loader is not None else None
        _UNIFORM_1I.append(ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_int, ctypes.c_int)(address) if address else None)
    return _UNIFORM_1I[0]
