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
]


@pytest.mark.parametrize("target, value", FOUND, ids=[f"found-{i}" for i in range(len(FOUND))])
def test_found_crashes_stay_fixed(target, value):
    {"build": check_build, "scene": check_scene, "config": check_config}[target](value)
