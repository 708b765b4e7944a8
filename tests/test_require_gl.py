"""A CI that demands the GL tests cannot pass by skipping them: without a GL driver they skip,
with `ENIGMA_PACK_REQUIRE_GL=1` (what `.ci/run` sets) they fail."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parent

PROBE = '''
import pytest

@pytest.mark.gl
def test_needs_gl(gl):
    assert gl is not None
'''


def test_gl_tests_skip_without_a_driver_and_fail_when_demanded(tmp_path):
    # The probe sits in tests/ so it gets this conftest (the `gl` fixture).
    probe = TESTS / f"test_zz_require_gl_probe_{os.getpid()}.py"
    probe.write_text(PROBE)
    try:
        env = dict(os.environ)
        env.pop("ENIGMA_PACK_REQUIRE_GL", None)
        env["__EGL_VENDOR_LIBRARY_FILENAMES"] = str(tmp_path / "no-such-vendor.json")
        cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(probe)]
        skipped = subprocess.run(cmd, cwd=TESTS.parent, env=env, capture_output=True, text=True, timeout=120)
        assert skipped.returncode == 0 and "1 skipped" in skipped.stdout, skipped.stdout[-2000:]
        env["ENIGMA_PACK_REQUIRE_GL"] = "1"
        failed = subprocess.run(cmd, cwd=TESTS.parent, env=env, capture_output=True, text=True, timeout=120)
        assert failed.returncode == 1 and "ENIGMA_PACK_REQUIRE_GL is set" in failed.stdout, failed.stdout[-2000:]
        del env["ENIGMA_PACK_REQUIRE_GL"]
        env["ENIGMA_REQUIRE_GL"] = "1"  # the shorter name works too
        again = subprocess.run(cmd, cwd=TESTS.parent, env=env, capture_output=True, text=True, timeout=120)
        assert again.returncode == 1, again.stdout[-2000:]
    finally:
        probe.unlink(missing_ok=True)
