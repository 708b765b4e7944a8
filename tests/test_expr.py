"""Custom-uniform expressions: grammar (Iris's parser vectors), resolution, runtime evaluation; enabled expressions."""

from __future__ import annotations

import importlib
import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from enigma_pack.core.diagnostics import Diagnostics, Severity, Span
from enigma_pack.core.expressions import FUNCTIONS as CORE_FUNCTIONS
from enigma_pack.parse.ast import PropEntry
from enigma_pack.parse.expr import parse_expr
from enigma_pack.resolve.custom_uniforms import FUNCTIONS, IRIS_UNIFORMS, resolve_custom_uniforms
from enigma_pack.resolve.enabled import evaluate_enabled

REPO = Path(__file__).resolve().parent.parent
PROPS = "shaders/shaders.properties"
VALUE = Span(PROPS, 7, 21)

# A checkout without `pip install -e .` has no `enigma_runtime` package; map `runtime/` to it the way
# the wheel does (pyproject's package-dir) so these tests run either way.
_LOAD_RUNTIME = f"""
import importlib, importlib.util, sys
try:
    import enigma_runtime
except ModuleNotFoundError:
    spec = importlib.util.spec_from_file_location(
        "enigma_runtime", {str(REPO / "runtime" / "__init__.py")!r},
        submodule_search_locations=[{str(REPO / "runtime")!r}])
    module = importlib.util.module_from_spec(spec)
    sys.modules["enigma_runtime"] = module
    spec.loader.exec_module(module)
"""
exec(_LOAD_RUNTIME)
rt = importlib.import_module("enigma_runtime.expr")


def parse(text: str):
    diags = Diagnostics()
    return parse_expr(text, VALUE, diags), diags


def ev(text: str, env=None, state=None):
    ast, diags = parse(text)
    assert ast is not None, [d.concise() for d in diags]
    return rt.evaluate(ast, env or {}, state)


# --- Iris ParserTest vectors --------------------------------------------------

SHOULD_PARSE = [
    "5", "-5", "thunk", "-thunk", "!thunk", "- ! thunk", "- - thunk", "a - a", "a - - a", "a + ! a",
    "a * ! a", "- a - a", "- a - - a", "- a + ! a", "- a * ! a", "a - - - - - - - - - - - - - - - a",
    "- - - - - - - - - - - - - - - - - - - - a", "- - - - - - - - - - - - - - - - - - - - - 5",
    "17 / 30 % 6", "12.0 + stone", "ohno()", "!uwu()", "smooth(3, 17, 15)", "!smooth(3, 17, 15)",
    "smooth(3, 17, 15,)", "(3)", "(5 + 3)", "(ohno(oh, no))", "(!ohno())", "(!ohno(oh, no))",
    "a * b / c % d", "a + b - c", "a == b && b != c || c < d || d >= e || e <= f && f > h",
    "a + b * c - d % r * f * f / f - u + u", "test.field", "test. field", "test .field", "test . field",
    "function(tabs,\tare,\tvalid)",
]

SHOULD_NOT_PARSE = [
    "5 -", "-5 -", "5 *", "-5 +", "* 5", "/ 9", "(", ")", ",", "(3", "3)", "(3,)", "3,", "(3,,)", "(,)",
    "(,5)", "(3,5)", "(3,5,)", "(5, * 3)", "(5, 3 *)", "ohno(", "ohno(,", "(ohno(oh, no),)",
    "(ohno(oh, no),5)", "ohno(,5)", "ohno(,)", "ohno(,,)", "stone,", ",stone", ",5", "5,", "5+,",
    "spaces in identifiers are not valid",
]

# Iris's CSV test ran with options whose && / || names were swapped but both at priority 3; our
# grammar also puts && and || on one left-associative level, so these rows hold exactly as written.
FULLY_EQUIVALENT = [
    ("a", "(a)"),
    ("a - b - c", "((a - b) - c)"),
    ("a * b - c", "((a * b) - c)"),
    ("a - b * c", "(a - (b * c))"),
    ("a * b / c % d", "(((a * b) / c) % d)"),
    ("a + b - c", "((a + b) - c)"),
    ("a == b && b != c || c < d || d >= e || e <= f && f > h",
     "((((((a == b) && (b != c)) || (c < d)) || (d >= e)) || (e <= f)) && (f > h))"),
    ("a + b * c - d % r * f * f / f - u + u", "((((a + (b * c)) - ((((d % r) * f) * f) / f)) - u) + u)"),
]


@pytest.mark.parametrize("text", SHOULD_PARSE, ids=SHOULD_PARSE)
def test_iris_should_parse(text):
    ast, diags = parse(text)
    assert ast is not None and len(diags) == 0
    json.dumps(ast)  # the AST goes into the manifest as is


@pytest.mark.parametrize("text", SHOULD_NOT_PARSE, ids=SHOULD_NOT_PARSE)
def test_iris_should_not_parse(text):
    ast, diags = parse(text)
    assert ast is None
    assert [d.code for d in diags] == ["EP150"]
    assert diags.has_errors
    span = next(iter(diags)).span
    assert span.path == PROPS and span.line == VALUE.line and span.column >= VALUE.column


@pytest.mark.parametrize("left,right", FULLY_EQUIVALENT, ids=[left for left, _ in FULLY_EQUIVALENT])
def test_iris_fully_equivalent(left, right):
    assert parse(left)[0] == parse(right)[0]
    assert parse(left)[0] != parse("q")[0]


# --- AST shape -------------------------------------------------------------------------------------

def var(name):
    return {"op": "var", "name": name}


def bin_(fn, lhs, rhs):
    return {"op": "bin", "fn": fn, "lhs": lhs, "rhs": rhs}


@pytest.mark.parametrize(
    "text,expected",
    [
        ("2", {"op": "int", "value": 2}),
        ("2.5", {"op": "num", "value": 2.5}),
        (".5", {"op": "num", "value": 0.5}),
        ("1.0f", {"op": "num", "value": 1.0}),
        ("1e-3", {"op": "num", "value": 0.001}),
        ("3000000000", {"op": "num", "value": 3e9}),
        ("true", {"op": "bool", "value": True}),
        ("false", {"op": "bool", "value": False}),
        ("a || b && c", bin_("&&", bin_("||", var("a"), var("b")), var("c"))),
        ("-a * b", bin_("*", {"op": "neg", "arg": var("a")}, var("b"))),
        ("!a == b", bin_("==", {"op": "not", "arg": var("a")}, var("b"))),
        ("a ≠ b", bin_("!=", var("a"), var("b"))),
        ("a ≤ b", bin_("<=", var("a"), var("b"))),
        ("a ≥ b", bin_(">=", var("a"), var("b"))),
        ("-sunPosition.y", {"op": "neg", "arg": {"op": "field", "of": var("sunPosition"), "field": "y"}}),
        ("gbufferModelView.0.1",
         {"op": "field", "field": "1", "of": {"op": "field", "field": "0", "of": var("gbufferModelView")}}),
        ("gbufferModelView . 0 . 1",
         {"op": "field", "field": "1", "of": {"op": "field", "field": "0", "of": var("gbufferModelView")}}),
        ("f(a, b,)", {"op": "call", "fn": "f", "args": [var("a"), var("b")]}),
        ("f()", {"op": "call", "fn": "f", "args": []}),
    ],
    ids=lambda v: v if isinstance(v, str) else "",
)
def test_ast_shape(text, expected):
    assert parse(text)[0] == expected


@pytest.mark.parametrize(
    "text,column,code,fragment",
    [
        ("5 -", 24, "EP150", "operand"),
        ("a & b", 23, "EP150", "`&`"),
        ("(3,)", 23, "EP150", "`,`"),
        ("a b", 23, "EP150", "Missing operator"),
        ("", 21, "EP150", "Empty"),
        ("1.2.3 + x", 21, "EP151", "`1.2.3`"),
        ("x + 0x10", 25, "EP151", "`0x10`"),
        ("v.0e", 23, "EP150", "field name `0e`"),
    ],
    ids=["trailing-operator", "single-ampersand", "tuple", "two-names", "empty", "bad-float", "hex", "bad-field"],
)
def test_syntax_error_points_inside_the_value(text, column, code, fragment):
    ast, diags = parse(text)
    assert ast is None
    (d,) = list(diags)
    assert (d.code, d.span.line, d.span.column) == (code, VALUE.line, column)
    assert fragment in d.message


# --- resolution --------------------------------------------------------------------------------------

def entries(text: str, path: str = PROPS) -> list[PropEntry]:
    """One ``key = value`` per line (enough for these tests), with exact spans."""
    out = []
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        key, _, rest = line.partition("=")
        value = rest.strip()
        value_col = len(line) - len(rest) + (len(rest) - len(rest.lstrip())) + 1
        out.append(PropEntry(key.strip(), value, Span(path, number, 1), Span(path, number, value_col)))
    return out


def resolve(text: str):
    diags = Diagnostics()
    return resolve_custom_uniforms(entries(text), diags), diags


def test_resolve_orders_by_dependency_and_records_names():
    result, diags = resolve(
        "uniform.float.c = a + b\n"
        "variable.float.a = b * rainStrength\n"
        "variable.float.b = sunPosition.y\n"
        "uniform.bool.d = 1 && 0\n"
        "other.key = 3\n"
    )
    assert len(diags) == 0
    assert [u.name for u in result] == ["b", "a", "c", "d"]
    by_name = {u.name: u for u in result}
    assert by_name["c"].depends == ("a", "b") and by_name["a"].uses == ("rainStrength",)
    assert by_name["a"].kind == "variable" and by_name["c"].kind == "uniform"
    assert by_name["b"].span == Span(PROPS, 3, 1)
    record = by_name["c"].to_json()
    assert record["expr"] == by_name["c"].ast and record["depends"] == ["a", "b"]
    json.dumps(record)


@pytest.mark.parametrize(
    "text,code,severity,fragment,help_fragment",
    [
        ("uniform.float.x = rainStrenght * 2", "EP154", "error", "`rainStrenght`", "`rainStrength`"),
        ("uniform.float.x = saturat(1)", "EP152", "error", "`saturat`", "`saturate`" if "saturate" in FUNCTIONS else None),
        ("uniform.float.x = sine(1)", "EP152", "error", "`sine`", "`sin`"),
        ("uniform.float.x = clamp(1, 2)", "EP153", "error", "3 arguments, got 2", None),
        ("uniform.float.x = if(true, 1)", "EP153", "error", "odd number", None),
        ("uniform.float.x = random(1)", "EP153", "error", "`random`", None),
        ("uniform.mat4.x = gbufferModelView", "EP155", "warning", "`mat4`", None),
        ("uniform.vec3.x = sunPosition.y", "EP158", "error", "declared `vec3`", None),
        ("uniform.float.x = sunPosition && true", "EP158", "error", "`&&`", None),
        ("uniform.vec2.x = vec2(1, 2) + sunPosition", "EP158", "error", "different sizes", None),
        ("uniform.float.x = gbufferModelView * 2", "EP158", "error", "matrix", None),
        ("uniform.float.x = vec3(1, 2)", "EP158", "error", "3 components", None),
        ("uniform.float.x = cameraPosition.w", "EP159", "error", "`.w`", None),
        ("uniform.float.x = rainStrength.x", "EP159", "error", "`.x`", None),
        ("uniform.float.x = gbufferModelView.4.x", "EP159", "error", "`.4`", None),
        ("uniform.float.my-x = 1", "EP160", "warning", "`my-x`", None),
        ("uniform.float = 1", "EP160", "warning", "no name", None),
        ("uniform.float.rainStrength = 1", "EP161", "warning", "built-in", None),
        ("uniform.float.x = sin", "EP154", "error", "function", "`sin(...)`"),
        ("uniform.float.x = (1 +", "EP150", "error", "operand", None),
    ],
    ids=[
        "unknown-name", "unknown-function-no-close", "unknown-function", "arity", "if-arity",
        "random-arity", "bad-type", "vector-from-scalar", "vector-in-logic", "vector-sizes", "matrix-math",
        "constructor-size", "component-outside", "field-of-scalar", "matrix-column", "bad-name",
        "no-name", "shadows-builtin", "function-as-value", "syntax",
    ],
)
def test_resolve_reports(text, code, severity, fragment, help_fragment):
    result, diags = resolve(text)
    assert result == []
    found = [d for d in diags if d.code == code]
    assert found, [d.concise() for d in diags]
    assert found[0].severity is Severity(severity)
    assert fragment in found[0].message
    if help_fragment:
        assert help_fragment in (found[0].help or "")


def test_a_custom_uniform_shadowing_a_builtin_is_dropped_and_its_name_reads_the_builtin():
    """Complementary v4: `rainStrength = clamp(rainStrength, …)` loads in Iris; no cycle, no error, and a
    later uniform using `rainStrength` reads the built-in."""
    result, diags = resolve("uniform.float.rainStrength = clamp(rainStrength, 0.0, 1.0)\n"
                            "uniform.float.wet = rainStrength * 2.0")
    assert [u.name for u in result] == ["wet"] and result[0].depends == ()
    assert [(d.code, d.severity) for d in diags] == [("EP161", Severity.WARNING)]


def test_unknown_name_points_at_the_name():
    _, diags = resolve("uniform.float.x = 2 * rainStrenght")
    (d,) = list(diags)
    assert (d.span.line, d.span.column, d.span.end_column) == (1, 23, 35)


def test_duplicate_name_keeps_the_first():
    result, diags = resolve("uniform.float.x = 1.0\nvariable.float.x = 2.0\n")
    assert [(u.name, u.ast["value"]) for u in result] == [("x", 1.0)]
    (d,) = list(diags)
    assert d.code == "EP156" and d.span.line == 2 and "1:1" in d.notes[0]


def test_cycle_is_named_and_dropped_with_its_users():
    result, diags = resolve(
        "variable.float.a = b + 1\n"
        "variable.float.b = a * 2\n"
        "uniform.float.c = a\n"
        "uniform.float.self = self\n"
        "uniform.float.ok = frameTime\n"
    )
    assert [u.name for u in result] == ["ok"]
    cycles = [d for d in diags if d.code == "EP157"]
    assert [d.message for d in cycles] == [
        "Custom uniforms form a cycle `a` -> `b` -> `a`",
        "Custom uniforms form a cycle `self` -> `self`",
    ]
    (dropped,) = [d for d in diags if d.code == "EP162"]
    assert "`c`" in dropped.message and "`a`" in dropped.message


def test_users_of_a_broken_definition_are_dropped():
    result, diags = resolve(
        "variable.float.bad = sin(\n"
        "uniform.float.user = bad * 2\n"
        "variable.float.wrong = nope\n"
        "uniform.float.user2 = wrong + 1\n"
        "uniform.float.fine = 3\n"
    )
    assert [u.name for u in result] == ["fine"]
    assert sorted(d.code for d in diags) == ["EP150", "EP154", "EP162", "EP162"]


@pytest.mark.parametrize(
    "declared,expr",
    [
        ("bool", "if(1, 1, 0)"), ("bool", "1 && 0"), ("int", "1 + 1"), ("float", "1 / 2"),
        ("vec3", "sunPosition * 2 - vec3(1)"), ("vec3", "cameraPositionInt"), ("vec4", "gbufferModelView.2"),
        ("float", "gbufferModelView.0.1"), ("vec2", "vec2(eyeBrightnessSmooth) / 240.0"),
        ("int", "eyeBrightness.y"), ("float", "smooth(1, rainStrength, 2, 5)"), ("float", "if(a, 1, b, 2.5, 3)"),
        ("vec3", "if(hasCeiling, sunPosition, moonPosition)"), ("float", "max(1, 2, 3, viewWidth)"),
        ("bool", "in(worldTime, 1, 2, 3)"), ("bool", "between(sunAngle, 0.0, 0.5)"),
        ("float", "min(endFlashIntensity, 0.5) * 2.0"), ("vec3", "endFlashPosition * previousEndFlashIntensity"),
    ],
    ids=lambda v: v,
)
def test_well_typed_expressions_resolve(declared, expr):
    result, diags = resolve(f"variable.bool.a = true\nvariable.bool.b = false\nuniform.{declared}.x = {expr}\n")
    assert len(diags) == 0, [d.concise() for d in diags]
    assert result[-1].name == "x"


def test_iris_uniform_table_has_the_documented_types():
    assert IRIS_UNIFORMS["gbufferModelView"] == "mat4" and IRIS_UNIFORMS["normalMatrix"] == "mat3"
    assert IRIS_UNIFORMS["cameraPositionInt"] == "ivec3" and IRIS_UNIFORMS["eyeBrightnessSmooth"] == "ivec2"
    assert IRIS_UNIFORMS["is_sneaking"] == "bool" and IRIS_UNIFORMS["blendFunc"] == "ivec4"
    assert len(IRIS_UNIFORMS) > 120


def test_runtime_gives_every_uniform_the_compiler_knows():
    """A name custom uniforms may use must have a value when the runtime evaluates them (the
    per-draw matrices are set per pass, the rest per frame)."""
    from enigma_runtime.scene import load_scene
    from enigma_runtime.uniforms import FrameState, frame_uniforms

    frame = frame_uniforms(load_scene(None), {"settings": {}, "shadow": {}, "custom_uniforms": []}, (64, 36), FrameState())
    per_pass = {"modelViewMatrix", "modelViewMatrixInverse", "normalMatrix", "projectionMatrix", "projectionMatrixInverse"}
    assert set(IRIS_UNIFORMS) - per_pass <= set(frame.values), sorted(set(IRIS_UNIFORMS) - per_pass - set(frame.values))
    assert frame.values["endFlashIntensity"] == 0.0  # the built-in world is the overworld


def test_runtime_implements_every_function_of_the_core_table():
    """One table of functions (enigma_pack.core.expressions): the compiler checks calls against it and
    the runtime evaluates every one of them (an unimplemented name raises EvalError)."""
    assert FUNCTIONS is CORE_FUNCTIONS and rt.FUNCTION_NAMES == frozenset(CORE_FUNCTIONS)
    for name, signature in CORE_FUNCTIONS.items():
        count = next(n for n in range(40) if signature.accepts(n))
        call = {"op": "call", "fn": name, "args": [{"op": "num", "value": 1.0}] * count}
        rt.evaluate(call, {"frameTime": 0.0})
    brief = (
        "sin cos tan asin acos atan atan2 torad todeg radians degrees min max clamp abs floor ceil exp exp2 "
        "exp10 log log2 log10 pow sqrt inversesqrt sign signum frac fmod round mix smooth if between equals "
        "in random randomInt vec2 vec3 vec4"
    ).split()
    assert set(brief) <= set(CORE_FUNCTIONS)


# --- runtime evaluation ------------------------------------------------------------------------------

IRIS_FUNCTION_VECTORS = [  # IrisFunctionsTest
    ("if(1, 1, 0)", "bool", True),
    ("if(true, true, false)", "bool", True),
    ("1 + 1", "int", 2),
    ("1 && 0", "bool", False),
    ("true && false", "bool", False),
]


@pytest.mark.parametrize("text,type_,expected", IRIS_FUNCTION_VECTORS, ids=[t for t, _, _ in IRIS_FUNCTION_VECTORS])
def test_iris_function_vectors(text, type_, expected):
    value = rt.coerce(ev(text), type_)
    assert value == expected and type(value) is type(expected)


def same(a, b) -> bool:
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return a == b and type(a) is type(b) and (not isinstance(a, float) or math.copysign(1, a) == math.copysign(1, b))


EXTREMES = [
    ("sqrt(-1)", math.nan), ("sqrt(0)", 0.0), ("log(0)", -math.inf), ("log(-1)", math.nan),
    ("log2(0)", -math.inf), ("log10(-5)", math.nan), ("pow(0, -1)", math.inf), ("pow(-0.0, -1)", -math.inf),
    ("pow(-8, 0.5)", math.nan), ("pow(10, 400)", math.inf), ("pow(-10, 401)", -math.inf),
    ("inversesqrt(0)", math.inf), ("inversesqrt(-1)", math.nan), ("1 / 0", math.inf), ("-1 / 0", -math.inf),
    ("0 / 0", math.nan), ("1 / -0.0", -math.inf), ("7 % 0", 0), ("7.5 % 0", math.nan), ("fmod(7, 0)", 0),
    ("exp(1000)", math.inf), ("exp2(5000)", math.inf), ("exp10(-400)", 0.0), ("asin(2)", math.nan),
    ("acos(-2)", math.nan), ("sin(1 / 0)", math.nan), ("tan(1 / 0)", math.nan), ("floor(1 / 0)", math.inf),
    ("ceil(0 / 0)", math.nan), ("frac(1 / 0)", math.nan), ("round(0 / 0)", math.nan),
    ("2147483647 + 1", -2147483648), ("-2147483647 - 2", 2147483647), ("abs(-2147483647 - 1)", -2147483648),
    ("toInt(0 / 0)", 0), ("toInt(1 / 0)", 2147483647), ("toInt(-1e20)", -2147483648),
    ("min(1, 0 / 0)", math.nan), ("degrees(1e308)", math.inf), ("sign(0 / 0)", math.nan),
]


@pytest.mark.parametrize("text,expected", EXTREMES, ids=[t for t, _ in EXTREMES])
def test_numerics_at_extremes_do_not_raise(text, expected):
    assert same(ev(text), expected), ev(text)


FUNCTION_VALUES = [
    ("sin(0)", 0.0), ("cos(0)", 1.0), ("atan2(1, 1)", math.pi / 4), ("atan(1, 1)", math.pi / 4),
    ("torad(180)", math.pi), ("todeg(pi)", 180.0), ("radians(90)", math.pi / 2), ("degrees(pi)", 180.0),
    ("min(3, 1, 2)", 1), ("max(3, 1.5)", 3.0), ("clamp(5, 0, 1)", 1), ("clamp(-0.5, 0.0, 1.0)", 0.0),
    ("abs(-3)", 3), ("abs(-2.5)", 2.5), ("floor(-1.5)", -2.0), ("ceil(1.2)", 2.0), ("exp(0)", 1.0),
    ("exp2(3)", 8.0), ("exp10(2)", 100.0), ("log(1)", 0.0), ("log(2, 8)", 3.0), ("log2(8)", 3.0),
    ("log10(1000)", 3.0), ("pow(2, 10)", 1024.0), ("sqrt(16)", 4.0), ("inversesqrt(4)", 0.5),
    ("sign(-3)", -1.0), ("signum(2)", 1.0), ("sign(0)", 0.0), ("frac(-0.25)", 0.75), ("fmod(-1, 3)", 2),
    ("fmod(-1.5, 1.0)", 0.5), ("-7 % 3", -1), ("7.5 % 2", 1.5), ("round(2.5)", 3.0), ("round(-2.5)", -2.0),
    ("mix(0, 10, 0.25)", 2.5), ("if(false, 1, true, 2, 3)", 2), ("if(false, 1, false, 2, 3)", 3),
    ("between(2, 1, 3)", True), ("between(4, 1, 3)", False), ("equals(1, 1.05, 0.1)", True),
    ("equals(1, 1.5, 0.1)", False), ("equals(2, 2)", True), ("in(2, 1, 2, 3)", True), ("in(5, 1, 2)", False),
    ("1 / 2", 0.5), ("7 / 2", 3.5), ("2 * 3", 6), ("2 * 3.0", 6.0), ("1 < 2 && 2 <= 2", True),
    ("!(1 > 2)", True), ("1 == 1.0", True), ("vec3(1)", (1.0, 1.0, 1.0)), ("vec2(1, 2).y", 2.0),
    ("vec3(1, 2, 3) * 2", (2.0, 4.0, 6.0)), ("vec2(1, 2) + vec2(3, 4)", (4.0, 6.0)),
    ("-vec2(1, -2)", (-1.0, 2.0)), ("vec4(vec2(1, 2), 3, 4).w", 4.0), ("ivec2(1.7, -1.7)", (1, -1)),
    ("abs(vec2(-1, 2))", (1.0, 2.0)), ("vec2(1, 2) == vec2(1, 2)", True), ("toFloat(2)", 2.0),
    ("edge(0.5, 0.7)", 1.0), ("3 - - 2", 5), ("- - 2", 2),
]


@pytest.mark.parametrize("text,expected", FUNCTION_VALUES, ids=[t for t, _ in FUNCTION_VALUES])
def test_function_values(text, expected):
    value = ev(text, {"pi": math.pi})
    if isinstance(expected, float):
        assert isinstance(value, float) and value == pytest.approx(expected)
    else:
        assert value == expected and type(value) is type(expected)


def test_matrix_fields_are_columns():
    columns = tuple(tuple(float(4 * c + r) for r in range(4)) for c in range(4))
    env = {"gbufferModelView": columns}
    assert ev("gbufferModelView.1.2", env) == 6.0
    assert ev("gbufferModelView.w", env) == columns[3]
    assert ev("gbufferModelView.2.x", env) == 8.0


def test_smooth_approaches_the_target_by_half_lives():
    state = rt.EvalState()
    env = {"frameTime": 1.0}
    got = [ev("smooth(x, 1, 4)", {**env, "x": x}, state) for x in (0.0, 1.0, 1.0, 0.0)]
    assert got[0] == 0.0  # the first evaluation returns the target
    assert got[1] == pytest.approx(0.5)  # one half-life up
    assert got[2] == pytest.approx(0.75)
    assert got[3] == pytest.approx(0.75 * 2 ** -0.25)  # going down uses the down half-life (4 s)


def test_smooth_state_is_per_call_site_and_ignores_the_id():
    state = rt.EvalState()
    ast, _ = parse("smooth(1, x, 1) + smooth(1, x * 0, 1)")
    first = rt.evaluate(ast, {"x": 10.0, "frameTime": 1.0}, state)
    second = rt.evaluate(ast, {"x": 0.0, "frameTime": 1.0}, state)
    assert first == 10.0 and second == pytest.approx(5.0)
    assert len(state.smooth) == 2


def test_smooth_without_frame_time_holds_its_value():
    state = rt.EvalState()
    ev("smooth(x, 1)", {"x": 3.0}, state)
    assert ev("smooth(x, 1)", {"x": 7.0}, state) == 3.0


def test_random_is_deterministic_from_the_seed():
    def draw(seed):
        state = rt.EvalState(seed=seed)
        return [ev("random()", {}, state) for _ in range(3)] + [ev("randomInt(5, 10)", {}, state)]

    assert draw(7) == draw(7) and draw(7) != draw(8)
    values = draw(3)
    assert all(0.0 <= v < 1.0 for v in values[:3]) and 5 <= values[3] < 10
    assert ev("randomInt(3, 3)") == 3 and ev("random(2, 2)") == 2.0


def test_evaluate_all_runs_in_dependency_order_and_coerces():
    result, diags = resolve(
        "uniform.vec3.v = vec3(a)\n"
        "variable.int.a = b + 1\n"
        "variable.float.b = 1.9\n"
        "uniform.bool.flag = if(1, 1, 0)\n"
    )
    assert len(diags) == 0
    records = [u.to_json() for u in reversed(result)]  # the runtime re-orders by `depends`
    values = rt.evaluate_all(records, {}, rt.EvalState())
    assert values == {"b": 1.9, "a": 2, "v": (2.0, 2.0, 2.0), "flag": True}
    assert type(values["a"]) is int


def test_evaluate_all_skips_what_it_cannot_compute():
    ast, _ = parse("missing + 1")
    state = rt.EvalState()
    records = [
        {"name": "x", "type": "float", "expr": ast, "depends": []},
        {"name": "y", "type": "float", "ast": {"op": "var", "name": "x"}, "depends": ["x"]},
        {"name": "z", "type": "float", "expr": {"op": "int", "value": 1}, "depends": []},
    ]
    assert rt.evaluate_all(records, {}, state) == {"z": 1.0}
    assert len(state.errors) == 2 and "`missing`" in state.errors[0]


def test_deep_nesting_is_a_diagnostic_not_a_crash():
    ast, diags = parse("- " * 5000 + "a")
    assert ast is None and [d.message for d in diags] == ["Expression is nested too deeply"]
    ast, diags = parse("m" + ".0" * 3000)
    assert ast is None and [d.code for d in diags] == ["EP150"]
    assert len(next(iter(diags)).message) < 80
    assert parse("(" * 3000 + "a" + ")" * 3000)[0] == {"op": "var", "name": "a"}
    diags = Diagnostics()
    assert evaluate_enabled("!" * 5000 + "BLOOM", VALUE, OPTIONS, diags) is True
    assert [d.code for d in diags] == ["EP163"]
    deep: dict = {"op": "int", "value": 1}
    for _ in range(5000):
        deep = {"op": "neg", "arg": deep}
    with pytest.raises(rt.EvalError):
        rt.evaluate(deep, {})


def test_evaluate_rejects_malformed_ast():
    with pytest.raises(rt.EvalError):
        rt.evaluate({"op": "call", "fn": "nope", "args": []}, {})
    with pytest.raises(rt.EvalError):
        rt.evaluate({"nope": 1}, {})


def test_runtime_expr_is_standalone():
    code = _LOAD_RUNTIME + (
        "import enigma_runtime.expr, sys\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in ('lark', 'networkx', 'moderngl')\n"
        "       or (m.startswith('enigma_pack')\n"
        "           and m not in ('enigma_pack', 'enigma_pack.core', 'enigma_pack.core.expressions'))]\n"
        "print(bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/", check=True)
    assert out.stdout.strip() == "[]"
    source = (REPO / "runtime" / "expr.py").read_text(encoding="utf-8")
    assert "eval(" not in source.replace("_Evaluator(", "").replace(".eval(", "").replace("def eval(", "")


# --- program.<name>.enabled ----------------------------------------------------------------------------

OPTIONS = {"BLOOM": True, "LOW": False, "DOF": False, "SHADOWS": True}
ENABLED = [
    ("BLOOM", True), ("LOW", False), ("true", True), ("1", True), ("false", False), ("0", False),
    ("!BLOOM", False), ("!!BLOOM", True), ("BLOOM && LOW", False), ("BLOOM || LOW", True),
    ("BLOOM || LOW && DOF", True),  # && binds tighter than || here
    ("(BLOOM || LOW) && DOF", False), ("  ! ( LOW )\t", True), ("SHADOWS&&BLOOM&&!LOW", True),
]


@pytest.mark.parametrize("text,expected", ENABLED, ids=[t for t, _ in ENABLED])
def test_enabled_expressions(text, expected):
    diags = Diagnostics()
    assert evaluate_enabled(text, VALUE, OPTIONS, diags) is expected
    assert len(diags) == 0


def test_enabled_unknown_name_counts_as_true_with_a_warning():
    diags = Diagnostics()
    assert evaluate_enabled("!BLOM", VALUE, OPTIONS, diags) is False  # BLOM → true, negated
    (d,) = list(diags)
    assert (d.code, d.severity, d.span.column) == ("EP164", Severity.WARNING, 22)
    assert "`BLOM`" in d.message and "`BLOOM`" in d.help
    diags = Diagnostics()
    assert evaluate_enabled("UNKNOWN_A || UNKNOWN_B", VALUE, OPTIONS, diags) is True
    assert [d.code for d in diags] == ["EP164", "EP164"]


@pytest.mark.parametrize(
    "text,column",
    [("BLOOM &&", 29), ("(BLOOM", 27), ("BLOOM & LOW", 27), ("", 21), ("BLOOM LOW", 27), ("a-b", 22)],
    ids=["dangling-and", "unclosed", "single-ampersand", "empty", "two-words", "bad-character"],
)
def test_enabled_parse_error_keeps_the_program_with_a_warning(text, column):
    diags = Diagnostics()
    assert evaluate_enabled(text, VALUE, {"BLOOM": False, "LOW": False}, diags) is True
    (d,) = list(diags)
    assert (d.code, d.severity, d.span.column) == ("EP163", Severity.WARNING, column)
