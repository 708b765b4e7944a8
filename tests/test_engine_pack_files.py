"""Check the engine pack's data files and GLSL sources as text: fallback table, defaults, programs, core.glsl."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml

from enigma_pack._paths import pack_path

SHADERS = pack_path("engine") / "shaders"
PROGRAM_DIR = SHADERS / "program"
INCLUDE_DIR = SHADERS / "include"

# Iris's format: every single program with its fallback (None = a root of the chain).
IRIS_FALLBACKS = [
    ("shadow", None),
    ("shadow_solid", "shadow"),
    ("shadow_cutout", "shadow"),
    ("shadow_water", "shadow"),
    ("shadow_entities", "shadow"),
    ("shadow_block", "shadow"),
    ("shadow_lightning", "shadow_entities"),
    ("gbuffers_basic", None),
    ("gbuffers_line", "gbuffers_basic"),
    ("gbuffers_textured", "gbuffers_basic"),
    ("gbuffers_textured_lit", "gbuffers_textured"),
    ("gbuffers_skybasic", "gbuffers_basic"),
    ("gbuffers_skytextured", "gbuffers_textured"),
    ("gbuffers_clouds", "gbuffers_textured"),
    ("gbuffers_terrain", "gbuffers_textured_lit"),
    ("gbuffers_terrain_solid", "gbuffers_terrain"),
    ("gbuffers_terrain_cutout", "gbuffers_terrain"),
    ("gbuffers_damagedblock", "gbuffers_terrain"),
    ("gbuffers_block", "gbuffers_terrain"),
    ("gbuffers_block_translucent", "gbuffers_block"),
    ("gbuffers_beaconbeam", "gbuffers_textured"),
    ("gbuffers_item", "gbuffers_textured_lit"),
    ("gbuffers_entities", "gbuffers_textured_lit"),
    ("gbuffers_entities_translucent", "gbuffers_entities"),
    ("gbuffers_lightning", "gbuffers_entities"),
    ("gbuffers_entities_glowing", "gbuffers_entities"),
    ("gbuffers_particles", "gbuffers_textured_lit"),
    ("gbuffers_particles_translucent", "gbuffers_particles"),
    ("gbuffers_armor_glint", "gbuffers_textured"),
    ("gbuffers_spidereyes", "gbuffers_textured"),
    ("gbuffers_hand", "gbuffers_textured_lit"),
    ("gbuffers_weather", "gbuffers_textured_lit"),
    ("gbuffers_water", "gbuffers_terrain"),
    ("gbuffers_hand_water", "gbuffers_hand"),
    ("dh_terrain", None),
    ("dh_shadow", None),
    ("dh_water", "dh_terrain"),
    ("dh_generic", "dh_terrain"),
    ("final", None),
]

# Iris's format notes column: default blend overrides.
IRIS_BLEND_DEFAULTS = [
    ("shadow", "off"),
    ("shadow_solid", "off"),
    ("shadow_cutout", "off"),
    ("shadow_water", "off"),
    ("shadow_entities", "off"),
    ("shadow_block", "off"),
    ("shadow_lightning", "off"),
    ("gbuffers_spidereyes", "SRC_ALPHA ONE ZERO ONE"),
]

BLEND_FACTORS = frozenset(
    "ZERO ONE SRC_COLOR ONE_MINUS_SRC_COLOR DST_COLOR ONE_MINUS_DST_COLOR SRC_ALPHA ONE_MINUS_SRC_ALPHA "
    "DST_ALPHA ONE_MINUS_DST_ALPHA SRC_ALPHA_SATURATE".split()
)

# Terminal programs the brief requires the engine to ship.
ENGINE_PROGRAMS = [
    "gbuffers_basic",
    "gbuffers_textured",
    "gbuffers_textured_lit",
    "gbuffers_skybasic",
    "gbuffers_skytextured",
    "gbuffers_terrain",
    "gbuffers_water",
    "gbuffers_clouds",
    "gbuffers_weather",
    "shadow",
    "final",
]

# Distant Horizons chains end at dh_* roots, which the runtime never draws and the engine does not ship.
UNSERVED_ROOTS = frozenset({"dh_terrain", "dh_shadow"})

# Iris's format plus the core-profile names: every uniform core.glsl must declare, with its type.
IRIS_UNIFORMS = [
    # §9.1 matrices
    ("gbufferModelView", "mat4"),
    ("gbufferModelViewInverse", "mat4"),
    ("gbufferPreviousModelView", "mat4"),
    ("gbufferProjection", "mat4"),
    ("gbufferProjectionInverse", "mat4"),
    ("gbufferPreviousProjection", "mat4"),
    ("shadowModelView", "mat4"),
    ("shadowModelViewInverse", "mat4"),
    ("shadowProjection", "mat4"),
    ("shadowProjectionInverse", "mat4"),
    ("dhProjection", "mat4"),
    ("dhProjectionInverse", "mat4"),
    ("dhPreviousProjection", "mat4"),
    ("modelViewMatrix", "mat4"),
    ("modelViewMatrixInverse", "mat4"),
    ("projectionMatrix", "mat4"),
    ("projectionMatrixInverse", "mat4"),
    ("textureMatrix", "mat4"),
    ("normalMatrix", "mat3"),
    ("chunkOffset", "vec3"),
    ("alphaTestRef", "float"),
    # §9.2 camera
    ("near", "float"),
    ("far", "float"),
    ("cameraPosition", "vec3"),
    ("eyeAltitude", "float"),
    ("previousCameraPosition", "vec3"),
    ("cameraPositionInt", "ivec3"),
    ("cameraPositionFract", "vec3"),
    ("previousCameraPositionInt", "ivec3"),
    ("previousCameraPositionFract", "vec3"),
    ("eyePosition", "vec3"),
    ("relativeEyePosition", "vec3"),
    ("playerLookVector", "vec3"),
    ("playerBodyVector", "vec3"),
    ("firstPersonCamera", "bool"),
    # §9.3 time
    ("worldTime", "int"),
    ("worldDay", "int"),
    ("moonPhase", "int"),
    ("frameCounter", "int"),
    ("frameTime", "float"),
    ("frameTimeCounter", "float"),
    ("currentDate", "ivec3"),
    ("currentTime", "ivec3"),
    ("currentYearTime", "ivec2"),
    ("cloudTime", "float"),
    # §9.4 world, weather, biome, fog
    ("rainStrength", "float"),
    ("wetness", "float"),
    ("thunderStrength", "float"),
    ("skyColor", "vec3"),
    ("fogColor", "vec3"),
    ("fogMode", "int"),
    ("fogShape", "int"),
    ("fogDensity", "float"),
    ("fogStart", "float"),
    ("fogEnd", "float"),
    ("biome", "int"),
    ("biome_category", "int"),
    ("biome_precipitation", "int"),
    ("rainfall", "float"),
    ("temperature", "float"),
    ("bedrockLevel", "int"),
    ("heightLimit", "int"),
    ("logicalHeightLimit", "int"),
    ("cloudHeight", "float"),
    ("hasCeiling", "bool"),
    ("hasSkylight", "bool"),
    ("ambientLight", "float"),
    ("lightningBoltPosition", "vec4"),
    ("dhFarPlane", "float"),
    ("dhNearPlane", "float"),
    ("dhRenderDistance", "int"),
    # §9.5 celestial
    ("sunAngle", "float"),
    ("shadowAngle", "float"),
    ("sunPosition", "vec3"),
    ("moonPosition", "vec3"),
    ("shadowLightPosition", "vec3"),
    ("upPosition", "vec3"),
    # §9.6 viewport
    ("viewWidth", "float"),
    ("viewHeight", "float"),
    ("aspectRatio", "float"),
    ("atlasSize", "ivec2"),
    ("gtextureSize", "ivec2"),
    ("iris_ScreenSize", "vec2"),
    # §9.6 eye and player state
    ("isEyeInWater", "int"),
    ("eyeBrightness", "ivec2"),
    ("eyeBrightnessSmooth", "ivec2"),
    ("blindness", "float"),
    ("darknessFactor", "float"),
    ("darknessLightFactor", "float"),
    ("nightVision", "float"),
    ("screenBrightness", "float"),
    ("playerMood", "float"),
    ("constantMood", "float"),
    ("hideGUI", "bool"),
    ("isRightHanded", "bool"),
    ("is_sneaking", "bool"),
    ("is_sprinting", "bool"),
    ("is_hurt", "bool"),
    ("is_invisible", "bool"),
    ("is_burning", "bool"),
    ("is_on_ground", "bool"),
    ("isSpectator", "bool"),
    ("currentPlayerHealth", "float"),
    ("maxPlayerHealth", "float"),
    ("currentPlayerHunger", "float"),
    ("maxPlayerHunger", "float"),
    ("currentPlayerArmor", "float"),
    ("maxPlayerArmor", "float"),
    ("currentPlayerAir", "float"),
    ("maxPlayerAir", "float"),
    ("pi", "float"),
    # §9.6 rendering state and ID maps
    ("entityColor", "vec4"),
    ("entityId", "int"),
    ("blockEntityId", "int"),
    ("currentRenderedItemId", "int"),
    ("renderStage", "int"),
    ("blendFunc", "ivec4"),
    ("heldItemId", "int"),
    ("heldItemId2", "int"),
    ("heldBlockLightValue", "int"),
    ("heldBlockLightValue2", "int"),
    ("heldBlockLightColor", "vec3"),
    ("heldBlockLightColor2", "vec3"),
    ("currentSelectedBlockId", "int"),
    ("currentSelectedBlockPos", "vec3"),
    ("currentColorSpace", "int"),
    ("centerDepthSmooth", "float"),
]

SAMPLERS = (
    ["gtexture", "lightmap", "normals", "specular", "noisetex"]
    + [f"colortex{i}" for i in range(16)]
    + [f"depthtex{i}" for i in range(3)]
    + [f"shadowtex{i}" for i in range(2)]
    + [f"shadowcolor{i}" for i in range(8)]
)

VERTEX_INPUTS = [
    ("vaPosition", "vec3"),
    ("vaColor", "vec4"),
    ("vaUV0", "vec2"),
    ("vaUV2", "ivec2"),
    ("vaNormal", "vec3"),
    ("mc_Entity", "vec4"),
    ("mc_midTexCoord", "vec2"),
    ("at_tangent", "vec4"),
    ("at_midBlock", "vec4"),
]

# Iris's format internal format names, plus the depth formats of the depth targets.
COLOR_FORMATS = frozenset(
    "RGBA R8 RG8 RGB8 RGBA8 R8_SNORM RG8_SNORM RGB8_SNORM RGBA8_SNORM R16 RG16 RGB16 RGBA16 R16_SNORM "
    "RG16_SNORM RGB16_SNORM RGBA16_SNORM R16F RG16F RGB16F RGBA16F R32F RG32F RGB32F RGBA32F R8I RG8I RGB8I "
    "RGBA8I R8UI RG8UI RGB8UI RGBA8UI R16I RG16I RGB16I RGBA16I R16UI RG16UI RGB16UI RGBA16UI R32I RG32I "
    "RGB32I RGBA32I R32UI RG32UI RGB32UI RGBA32UI R3_G3_B2 RGB5_A1 RGB10_A2 R11F_G11F_B10F RGB9_E5".split()
)
DEPTH_FORMATS = frozenset({"DEPTH_COMPONENT16", "DEPTH_COMPONENT24", "DEPTH_COMPONENT32F"})

# Identifiers of the compatibility profile that a `#version 330 core` source must not use.
COMPAT_ONLY = ["gl_ModelViewMatrix", "gl_ProjectionMatrix", "texture2D", "gl_FragData", "gl_FragColor",
               "gl_Vertex", "gl_MultiTexCoord0", "ftransform", "attribute", "varying"]

PROGRAM_FILES = sorted(PROGRAM_DIR.glob("*.[vfgc]sh"))
# The stage files of the programs above (program/ may also hold shared helpers such as fullscreen.vsh).
ENGINE_PROGRAM_FILES = [PROGRAM_DIR / f"{name}.{ext}" for name in ENGINE_PROGRAMS for ext in ("vsh", "fsh")]
INCLUDE_FILES = sorted(INCLUDE_DIR.glob("*.glsl"))
ALL_GLSL = PROGRAM_FILES + INCLUDE_FILES


def _rel(path: Path) -> str:
    return path.relative_to(SHADERS).as_posix()


def _load_json(name: str) -> dict:
    return json.loads((SHADERS / name).read_text(encoding="utf-8"))


def _strip_comments(text: str) -> str:
    """Drop `//` and `/* */` comments, keeping line breaks so line numbers stay meaningful."""
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def _conditions_by_line(text: str) -> list[tuple[str, tuple[str, ...]]]:
    """Pair each line of GLSL with the stack of preprocessor conditions enclosing it."""
    stack: list[str] = []
    out = []
    for line in text.splitlines():
        stripped = line.strip()
        if re.match(r"#\s*(if|ifdef|ifndef)\b", stripped):
            stack.append(stripped)
        elif re.match(r"#\s*(else|elif)\b", stripped):
            stack[-1] = f"{stack[-1]} / {stripped}"
        elif re.match(r"#\s*endif\b", stripped):
            stack.pop()
        out.append((line, tuple(stack)))
    return out


def _includes(path: Path) -> list[Path]:
    """Targets of the `#include` lines of one file (`/` = the shaders root, else relative)."""
    targets = []
    for line in path.read_text(encoding="utf-8").splitlines():
        m = re.match(r'\s*#include\s+"([^"]+)"', line)
        if m:
            target = m.group(1)
            base = SHADERS if target.startswith("/") else path.parent
            targets.append((base / target.lstrip("/")).resolve())
    return targets


def _chain(program: str, fallbacks: dict) -> list[str]:
    chain = [program]
    while fallbacks[chain[-1]] is not None:
        nxt = fallbacks[chain[-1]]
        assert nxt in fallbacks, f"`{chain[-1]}` falls back to unknown `{nxt}`"
        assert nxt not in chain, f"fallback cycle {chain + [nxt]}"
        chain.append(nxt)
    return chain


# ---------------------------------------------------------------------------------------------------
# bundle.json
# ---------------------------------------------------------------------------------------------------


def test_bundle_json_declares_the_engine_bundle():
    bundle = _load_json("bundle.json")
    assert bundle["name"] == "engine"
    assert bundle["version"] == "1"
    assert bundle["include_mode"] == "once"
    assert isinstance(bundle["description"], str) and bundle["description"].strip()


# ---------------------------------------------------------------------------------------------------
# fallback_rule.json
# ---------------------------------------------------------------------------------------------------


def test_fallback_rule_has_schema_one_and_exactly_the_iris_programs():
    rule = _load_json("fallback_rule.json")
    assert rule["schema"] == 1
    assert set(rule) == {"schema", "fallbacks", "blend_defaults"}
    assert sorted(rule["fallbacks"]) == sorted(name for name, _ in IRIS_FALLBACKS)


@pytest.mark.parametrize(("program", "fallback"), IRIS_FALLBACKS, ids=[name for name, _ in IRIS_FALLBACKS])
def test_fallback_rule_row_matches_iris(program, fallback):
    assert _load_json("fallback_rule.json")["fallbacks"][program] == fallback


@pytest.mark.parametrize("program", [name for name, _ in IRIS_FALLBACKS])
def test_fallback_chain_ends_at_a_root_without_cycle(program):
    fallbacks = _load_json("fallback_rule.json")["fallbacks"]
    chain = _chain(program, fallbacks)
    assert fallbacks[chain[-1]] is None
    assert len(chain) <= len(fallbacks)


@pytest.mark.parametrize("program", [name for name, _ in IRIS_FALLBACKS])
def test_fallback_chain_reaches_a_program_the_engine_ships(program):
    fallbacks = _load_json("fallback_rule.json")["fallbacks"]
    chain = _chain(program, fallbacks)
    if chain[-1] in UNSERVED_ROOTS:
        pytest.skip("Distant Horizons programs have no engine program")
    shipped = [p for p in chain if (PROGRAM_DIR / f"{p}.vsh").is_file() and (PROGRAM_DIR / f"{p}.fsh").is_file()]
    assert shipped, f"no program of the chain {chain} is in the engine pack"


@pytest.mark.parametrize(("program", "blend"), IRIS_BLEND_DEFAULTS, ids=[name for name, _ in IRIS_BLEND_DEFAULTS])
def test_blend_default_matches_iris(program, blend):
    assert _load_json("fallback_rule.json")["blend_defaults"][program] == blend


def test_blend_defaults_hold_only_known_programs_and_valid_modes():
    rule = _load_json("fallback_rule.json")
    assert set(rule["blend_defaults"]) == {name for name, _ in IRIS_BLEND_DEFAULTS}
    for program, mode in rule["blend_defaults"].items():
        assert program in rule["fallbacks"]
        if mode != "off":
            factors = mode.split(" ")
            assert len(factors) == 4 and set(factors) <= BLEND_FACTORS, (program, mode)


# ---------------------------------------------------------------------------------------------------
# defaults.yaml
# ---------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def defaults() -> dict:
    return yaml.safe_load((SHADERS / "defaults.yaml").read_text(encoding="utf-8"))


def _is_rgba(value) -> bool:
    return (isinstance(value, list) and len(value) == 4
            and all(isinstance(c, (int, float)) and not isinstance(c, bool) and 0.0 <= c <= 1.0 for c in value))


def test_defaults_top_level_sections(defaults):
    assert set(defaults) == {"schema", "colortex", "depthtex", "shadowtex", "shadowcolor", "shadow", "pack"}
    assert defaults["schema"] == 1


@pytest.mark.parametrize(
    ("section", "count"),
    [("colortex", 16), ("depthtex", 3), ("shadowtex", 2), ("shadowcolor", 8)],
    ids=["colortex", "depthtex", "shadowtex", "shadowcolor"],
)
def test_defaults_have_every_target_of_a_kind(defaults, section, count):
    # Keyed by integer index, the way the target plan looks them up.
    assert list(defaults[section]) == list(range(count))


@pytest.mark.parametrize("index", range(16), ids=[f"colortex{i}" for i in range(16)])
def test_colortex_default_has_valid_keys(defaults, index):
    entry = defaults["colortex"][index]
    assert set(entry) == {"format", "clear", "clear_color", "mipmaps"}
    assert entry["format"] == "RGBA8" and entry["format"] in COLOR_FORMATS
    assert entry["clear"] is True
    assert entry["mipmaps"] is False
    expected = {0: "fog", 1: [1.0, 1.0, 1.0, 1.0]}.get(index, [0.0, 0.0, 0.0, 0.0])
    assert entry["clear_color"] == expected
    assert entry["clear_color"] == "fog" or _is_rgba(entry["clear_color"])


@pytest.mark.parametrize("index", range(8), ids=[f"shadowcolor{i}" for i in range(8)])
def test_shadowcolor_default_is_cleared_white(defaults, index):
    entry = defaults["shadowcolor"][index]
    assert set(entry) == {"format", "clear", "clear_color", "mipmaps", "nearest"}
    assert entry["format"] == "RGBA8"
    assert entry["clear"] is True
    assert entry["clear_color"] == [1.0, 1.0, 1.0, 1.0]
    assert entry["mipmaps"] is False and entry["nearest"] is False


@pytest.mark.parametrize(
    ("section", "index"),
    [("depthtex", i) for i in range(3)] + [("shadowtex", i) for i in range(2)],
    ids=[f"depthtex{i}" for i in range(3)] + [f"shadowtex{i}" for i in range(2)],
)
def test_depth_default_is_a_cleared_depth_format(defaults, section, index):
    entry = defaults[section][index]
    expected_keys = {"format", "clear", "clear_depth"}
    if section == "shadowtex":
        expected_keys |= {"mipmaps", "nearest"}
    assert set(entry) == expected_keys
    assert entry["format"] == "DEPTH_COMPONENT24" and entry["format"] in DEPTH_FORMATS
    assert entry["clear"] is True
    assert entry["clear_depth"] == 1.0


def test_shadow_defaults_match_iris(defaults):
    assert defaults["shadow"] == {
        "shadowMapResolution": 1024,
        "shadowDistance": 160.0,
        "shadowNearPlane": 0.05,
        "shadowFarPlane": 256.0,
        "shadowDistanceRenderMul": -1.0,
        "shadowIntervalSize": 2.0,
        "shadowMapFov": None,
        "shadowHardwareFiltering": False,
    }
    assert isinstance(defaults["shadow"]["shadowMapResolution"], int)


def test_pack_defaults_match_iris(defaults):
    assert defaults["pack"] == {
        "noiseTextureResolution": 256,
        "sunPathRotation": 0.0,
        "ambientOcclusionLevel": 1.0,
        "wetnessHalflife": 600.0,
        "drynessHalflife": 200.0,
        "eyeBrightnessHalflife": 10.0,
        "centerDepthHalflife": 1.0,
    }


# ---------------------------------------------------------------------------------------------------
# Programs
# ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("program", ENGINE_PROGRAMS)
def test_engine_ships_vertex_and_fragment_of_program(program):
    assert (PROGRAM_DIR / f"{program}.vsh").is_file()
    assert (PROGRAM_DIR / f"{program}.fsh").is_file()


def test_every_engine_fragment_program_is_an_iris_program():
    stems = {p.stem for p in PROGRAM_DIR.glob("*.fsh")}
    assert stems == set(ENGINE_PROGRAMS)
    assert stems <= {name for name, _ in IRIS_FALLBACKS}


@pytest.mark.parametrize("path", PROGRAM_FILES, ids=_rel)
def test_program_starts_with_version_330_core(path):
    first_line = path.read_text(encoding="utf-8").splitlines()[0]
    assert first_line == "#version 330 core"


@pytest.mark.parametrize("path", ENGINE_PROGRAM_FILES, ids=_rel)
def test_program_includes_core(path):
    assert (INCLUDE_DIR / "core.glsl").resolve() in _includes(path)


@pytest.mark.parametrize(
    "path", [p for p in ENGINE_PROGRAM_FILES if p.suffix == ".fsh" and p.stem != "final"], ids=_rel
)
def test_gbuffers_and_shadow_fragments_write_colortex0(path):
    text = path.read_text(encoding="utf-8")
    assert re.findall(r"/\*\s*RENDERTARGETS:\s*([^*]*?)\s*\*/", text) == ["0"]
    assert "layout(location = 0) out vec4" in text


def test_final_writes_location_zero_from_colortex0():
    fsh = (PROGRAM_DIR / "final.fsh").read_text(encoding="utf-8")
    vsh = (PROGRAM_DIR / "final.vsh").read_text(encoding="utf-8")
    assert "layout(location = 0) out vec4" in fsh
    assert "#define ENIGMA_USE_COLORTEX0" in fsh
    assert "RENDERTARGETS" not in fsh
    assert "enigmaFullscreenPosition()" in vsh and "vaUV0" in vsh


@pytest.mark.parametrize("path", ENGINE_PROGRAM_FILES, ids=_rel)
def test_sampler_opt_ins_come_before_the_core_include(path):
    lines = path.read_text(encoding="utf-8").splitlines()
    include_at = next(i for i, line in enumerate(lines) if "/include/core.glsl" in line)
    for i, line in enumerate(lines):
        if line.startswith("#define ENIGMA_USE_"):
            assert i < include_at, f"line {i + 1}: `{line}` comes after the core include"


# ---------------------------------------------------------------------------------------------------
# All engine GLSL
# ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("path", ALL_GLSL, ids=_rel)
def test_source_uses_core_profile_only(path):
    code = _strip_comments(path.read_text(encoding="utf-8"))
    for name in COMPAT_ONLY:
        assert not re.search(rf"\b{name}\b", code), f"`{name}` is not core profile"


@pytest.mark.parametrize("path", ALL_GLSL, ids=_rel)
def test_no_include_directive_inside_a_comment(path):
    # moderngl expands an include directive wherever it appears, comments included.
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if re.search(r'#\s*include\s*"', line):
            assert re.match(r'\s*#include\s+"[^"]+"\s*$', line), f"line {number}: `{line.strip()}`"


@pytest.mark.parametrize("path", INCLUDE_FILES, ids=_rel)
def test_include_has_guard_and_no_version(path):
    lines = [line for line in path.read_text(encoding="utf-8").splitlines() if line.startswith("#")]
    guard = f"ENIGMA_{path.stem.upper()}_GLSL"
    assert lines[0] == f"#ifndef {guard}"
    assert lines[1] == f"#define {guard}"
    assert lines[-1].startswith("#endif")
    assert not any(line.startswith("#version") for line in lines)


def test_engine_include_graph_resolves_without_cycle():
    graph = {path.resolve(): _includes(path) for path in ALL_GLSL}
    for targets in graph.values():
        for target in targets:
            assert target.is_file(), f"missing include `{target}`"
            assert SHADERS.resolve() in target.parents

    def visit(node, trail):
        assert node not in trail, f"include cycle through `{node.name}`"
        for child in graph.get(node, []):
            visit(child, trail | {node})

    for node in graph:
        visit(node, frozenset())


# ---------------------------------------------------------------------------------------------------
# core.glsl
# ---------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def core_lines() -> list[tuple[str, tuple[str, ...]]]:
    return _conditions_by_line((INCLUDE_DIR / "core.glsl").read_text(encoding="utf-8"))


def test_core_has_include_guard():
    lines = (INCLUDE_DIR / "core.glsl").read_text(encoding="utf-8").splitlines()
    directives = [line for line in lines if line.startswith("#")]
    assert directives[:2] == ["#ifndef ENIGMA_CORE_GLSL", "#define ENIGMA_CORE_GLSL"]


@pytest.mark.parametrize(("name", "glsl_type"), IRIS_UNIFORMS, ids=[name for name, _ in IRIS_UNIFORMS])
def test_core_declares_uniform_unconditionally(core_lines, name, glsl_type):
    found = [(line, conds) for line, conds in core_lines
             if re.match(rf"uniform\s+\w+\s+{name}\s*;", line.strip())]
    assert len(found) == 1, f"`{name}` declared {len(found)} times"
    line, conds = found[0]
    assert line.split()[1] == glsl_type
    # Only the include guard may enclose an always-present uniform.
    assert conds == ("#ifndef ENIGMA_CORE_GLSL",)


def test_core_declares_no_uniform_outside_the_tables(core_lines):
    declared = {re.match(r"uniform\s+\w+\s+(\w+)", line.strip()).group(1)
                for line, _ in core_lines if line.strip().startswith("uniform ")}
    assert declared == {name for name, _ in IRIS_UNIFORMS} | set(SAMPLERS)


@pytest.mark.parametrize("sampler", SAMPLERS)
def test_core_declares_sampler_only_behind_its_macro(core_lines, sampler):
    found = [(line.split()[1], conds) for line, conds in core_lines
             if re.match(rf"uniform\s+\w+\s+{sampler}\s*;", line.strip())]
    if sampler.startswith("shadowtex"):
        # A comparison sampler under hardware filtering, a plain one otherwise.
        assert [t for t, _ in found] == ["sampler2DShadow", "sampler2D"]
        assert [c[-1] for _, c in found] == ["#ifdef ENIGMA_SHADOW_HARDWARE_FILTERING",
                                            "#ifdef ENIGMA_SHADOW_HARDWARE_FILTERING / #else"]
        assert all(c[-2] == f"#ifdef ENIGMA_USE_{sampler.upper()}" for _, c in found)
    else:
        assert [t for t, _ in found] == ["sampler2D"]
        assert found[0][1][-1] == f"#ifdef ENIGMA_USE_{sampler.upper()}"


@pytest.mark.parametrize(("name", "glsl_type"), VERTEX_INPUTS, ids=[name for name, _ in VERTEX_INPUTS])
def test_core_declares_vertex_input_in_the_vertex_stage_only(core_lines, name, glsl_type):
    found = [(line, conds) for line, conds in core_lines if re.search(rf"\bin\s+\w+\s+{name}\s*;", line)]
    assert len(found) == 1
    line, conds = found[0]
    assert re.search(rf"\bin\s+{glsl_type}\s+{name}\s*;", line)
    assert "defined(ENIGMA_STAGE_VERTEX)" in conds[-1]


def test_core_vertex_input_locations_are_distinct(core_lines):
    locations = [int(m.group(1)) for line, _ in core_lines
                 if (m := re.match(r"layout\(location = (\d+)\) in ", line.strip()))]
    assert len(locations) == len(VERTEX_INPUTS)
    assert len(set(locations)) == len(locations)


def test_core_helpers_that_read_vertex_inputs_are_vertex_only(core_lines):
    input_names = [name for name, _ in VERTEX_INPUTS]
    for line, conds in core_lines:
        code = _strip_comments(line)
        if any(re.search(rf"\b{name}\b", code) for name in input_names) and " in " not in code:
            assert "#ifdef ENIGMA_HAS_VERTEX_INPUTS" in conds, line


def test_core_fragment_helpers_are_fragment_only(core_lines):
    for line, conds in core_lines:
        if "gl_FragCoord" in _strip_comments(line):
            assert "#ifdef ENIGMA_STAGE_FRAGMENT" in conds, line


def test_constants_define_math_constants():
    text = (INCLUDE_DIR / "constants.glsl").read_text(encoding="utf-8")
    for name in ("PI", "TAU", "HALF_PI", "INV_PI", "EPSILON"):
        assert re.search(rf"^const float {name} = ", text, re.M), name
    assert '#include "constants.glsl"' in (INCLUDE_DIR / "core.glsl").read_text(encoding="utf-8")
