"""Shared fixtures: pack factories, golden comparison, the CLI runner, and a GL context (llvmpipe)."""

from __future__ import annotations

from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent


def pytest_addoption(parser):
    parser.addoption("--update-goldens", action="store_true", help="Rewrite golden files from current output")


_CACHE_DIR: str | None = None


def pytest_configure(config):
    """The on-disk caches (build, driver) of this test session live in a folder of its own, removed
    at the end: tests never read what an earlier run or the user's own builds left behind."""
    global _CACHE_DIR
    import os
    import tempfile

    if "ENIGMA_PACK_CACHE" not in os.environ:
        _CACHE_DIR = tempfile.mkdtemp(prefix="enigma-pack-test-cache-")
        os.environ["ENIGMA_PACK_CACHE"] = _CACHE_DIR


def pytest_unconfigure(config):
    import os
    import shutil

    if _CACHE_DIR is not None:
        os.environ.pop("ENIGMA_PACK_CACHE", None)
        shutil.rmtree(_CACHE_DIR, ignore_errors=True)


@pytest.fixture
def update_goldens(request) -> bool:
    return request.config.getoption("--update-goldens")


@pytest.fixture
def make_pack(tmp_path):
    """Write ``{relative path: text}`` into a fresh pack folder and return its path."""

    def make(files: dict[str, str | bytes], name: str = "pack") -> Path:
        root = tmp_path / name
        for rel, content in files.items():
            p = root / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            if isinstance(content, bytes):
                p.write_bytes(content)
            else:
                p.write_text(content, encoding="utf-8")
        root.mkdir(parents=True, exist_ok=True)
        return root

    return make


@pytest.fixture
def runner():
    from click.testing import CliRunner

    return CliRunner()


@pytest.fixture(autouse=True)
def _no_color(monkeypatch):
    monkeypatch.setenv("NO_COLOR", "1")
    monkeypatch.setenv("COLUMNS", "200")


# -- the runtime's GL context and scene, shared by the runtime test modules ---------------------


@pytest.fixture(scope="module")
def gl():
    """A runtime GL context (EGL: llvmpipe here, NVIDIA on a GPU machine); skips without a driver."""
    from enigma_runtime.context import ContextError, create_context

    try:
        ctx = create_context()
    except ContextError as exc:
        import os

        if os.environ.get("ENIGMA_PACK_REQUIRE_GL") or os.environ.get("ENIGMA_REQUIRE_GL"):
            # A CI that demands the GL tests (`.ci/run`) must not pass by skipping them.
            pytest.fail(f"ENIGMA_PACK_REQUIRE_GL is set, but there is no GL context: {exc}")
        pytest.skip(str(exc))
    yield ctx
    ctx.release()


@pytest.fixture(scope="module")
def scene():
    from enigma_runtime.scene import load_scene

    return load_scene(None)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """``built(name) -> (manifest, root)`` for a pack of ``tests/runtime_packs/``, built once per module."""
    from enigma_pack.build import build_pack
    from enigma_pack.core.manifest import load

    cache: dict[str, tuple[dict, Path]] = {}
    base = tmp_path_factory.mktemp("runtime_builds")

    def get(name: str):
        if name not in cache:
            result = build_pack(TESTS / "runtime_packs" / name, base / name)
            assert result.ok, [d.concise() for d in result.errors]
            cache[name] = (load(base / name), base / name)
        return cache[name]

    return get
