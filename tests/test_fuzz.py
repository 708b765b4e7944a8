"""Fuzzing the pack readers with grammar-shaped inputs (tests/fuzz_targets.py): a coded diagnostic
with an in-bounds span, or a result — never an exception. A bounded number of examples per target
here; `benchmarks/fuzz.py` runs the long profile. Inputs that once crashed a reader are kept below
as fixtures."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from fuzz_targets import TARGETS, check_build, check_config, check_scene

EXAMPLES = 25  # per target in CI (each is a build of a small pack: ~0.05 s)


@pytest.mark.parametrize("name", list(TARGETS))
def test_fuzz(name):
    strategy, check = TARGETS[name]

    @settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(strategy)
    def run(value):
        check(value)

    run()


# Inputs the fuzzer found that crashed a reader, kept so they never come back.
FOUND: list[tuple[str, object]] = [
    ("scene", "unknown: 1"),  # an unknown top-level key with no near miss: IndexError in the scene reader
    ("config", "\x00enes: [default, sunset]"),  # a NUL: yaml's reader raised before the loader's try
    # Lone CRs: Java's Properties (and the reader) break lines there, the span check counted LFs only;
    # the check now counts as every span does (enigma_pack.core.lines). Found by CI's hypothesis.
    ("build", {"shaders/block.properties": "\rlock.10 = minecraft:stone minecraft:dirt\n\rlock.10 = minecraft:stone "
                                           "minecraft:dirt",
               "shaders/gbuffers_terrain.fsh": "#version 330 core\nvoid main() {}\n"}),
    # `=` is YAML 1.1's `!!value`, which the safe loader cannot construct: a ConstructorError escaped
    # the configuration reader (found by the long run).
    ("config", "unknown: 1\nprofiles: [LOW, HIGH]\nsize: [=, 1]"),
    ("config", "goldens: !foo x\ntolerance: {mean: =}"),
    # A form feed and a U+2028 in comments: str.splitlines broke lines there, editors and drivers do not.
    ("build", {"shaders/composite.fsh": "#version 330 core\n// \x0c\n// \u2028\n#include \"/none.glsl\"\n"
                                        "void main() {}\n"}),
]


@pytest.mark.parametrize("target, value", FOUND, ids=[f"found-{i}" for i in range(len(FOUND))])
def test_found_crashes_stay_fixed(target, value):
    {"build": check_build, "scene": check_scene, "config": check_config}[target](value)


def test_a_file_name_that_is_not_utf8_is_left_out_with_a_warning(tmp_path, runner):
    """Latin-1 bytes in a file or folder name: built, the file left out, an escaped name in EP109
    (the manifest could not hold the name; before, `build` ended in a UnicodeEncodeError)."""
    import os

    from enigma_pack.cli import main

    root = tmp_path / "pack"
    (root / "shaders").mkdir(parents=True)
    (root / "shaders" / "composite.fsh").write_text("#version 330 core\nvoid main() {}\n")
    # The same pack without the odd names first: the build cache must not serve its (EP109-free)
    # result for the pack with them.
    assert runner.invoke(main, ["build", str(root), "-o", str(tmp_path / "plain")]).exit_code == 0
    shaders = os.fsencode(root / "shaders")
    with open(shaders + b"/caf\xe9.fsh", "wb") as f:
        f.write(b"#version 330 core\nvoid main() {}\n")
    os.makedirs(shaders + b"/d\xff")
    with open(shaders + b"/d\xff/x.glsl", "wb") as f:
        f.write(b"// x\n")
    r = runner.invoke(main, ["build", str(root), "-o", str(tmp_path / "out"), "--warnings", "--format", "concise"])
    assert r.exit_code == 0, r.output
    assert "Traceback" not in r.output
    assert "EP109 `shaders/caf\\xe9.fsh`" in r.stderr and "EP109 `shaders/d\\xff/`" in r.stderr
    assert (tmp_path / "out" / "manifest.json").is_file()
