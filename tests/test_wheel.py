"""A wheel built from the repo carries the grammars, the runtime and the packs: installed into a fresh
venv, `enigma-pack build` works from another folder."""

from __future__ import annotations

import json
import os
import site
import subprocess
import sys
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_wheel_install_runs_from_elsewhere(tmp_path):
    wheels = tmp_path / "wheels"
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(wheels), str(REPO)],
        capture_output=True, text=True,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    (wheel,) = wheels.glob("enigma_pack-*.whl")
    import zipfile

    names = set(zipfile.ZipFile(wheel).namelist())
    assert "enigma_pack/grammars/properties.lark" in names
    assert "enigma_pack/packs/engine/shaders/include/core.glsl" in names
    assert "enigma_pack/manifest/manifest.schema.json" in names
    assert any(n.startswith("enigma_runtime/") for n in names)
    assert not any(n.startswith("runtime/") for n in names)

    env_dir = tmp_path / "venv"
    # System site packages provide the dependencies (no network needed); the wheel itself goes in the venv.
    venv.EnvBuilder(system_site_packages=True, with_pip=False).create(env_dir)
    py = env_dir / "bin" / "python"
    r = subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps", "-q", str(wheel)],
        capture_output=True, text=True,
    )
    if r.returncode != 0 and "no such option: --python" in r.stderr:
        r = subprocess.run(
            [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
             str(next((env_dir / "lib").glob("python*")) / "site-packages"), str(wheel)],
            capture_output=True, text=True,
        )
    assert r.returncode == 0, r.stderr[-3000:]
    if sys.prefix != sys.base_prefix:
        # Run from a venv, "system site packages" are the base interpreter's, which lack the
        # dependencies: point the new venv at this environment's site-packages instead. Paths of a
        # .pth are appended after the venv's own, and .pth hooks there (this checkout's editable
        # install) are not run, so the wheel's copy is the one imported.
        site_dir = next((env_dir / "lib").glob("python*")) / "site-packages"
        (site_dir / "test_env_deps.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    code = (
        "import sys, enigma_pack, enigma_runtime; from enigma_pack.cli import main;"
        "print(enigma_pack.__file__); print(enigma_runtime.__file__);"
        f"sys.argv=['enigma-pack','build',{str(REPO / 'tests' / 'packs' / 'flips')!r},'-o','out'];"
        "main()"
    )
    r = subprocess.run([str(py), "-c", code], capture_output=True, text=True, cwd=elsewhere, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    where = r.stdout.splitlines()[:2]
    assert all(str(env_dir) in w for w in where), where
    m = json.loads((elsewhere / "out" / "manifest.json").read_text())
    assert m["passes"][-1]["id"] == "final" and m["passes"][-1]["resolution"]["layer"] == "engine"
