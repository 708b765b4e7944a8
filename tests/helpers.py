"""Golden-file helpers: compare a produced folder with ``tests/golden/<name>/`` and explain the diff."""

from __future__ import annotations

import difflib
import shutil
from pathlib import Path

GOLDEN = Path(__file__).resolve().parent / "golden"


def _tree(root: Path, skip) -> dict[str, bytes]:
    out = {}
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        if p.is_file() and not skip(rel):
            out[rel] = p.read_bytes()
    return out


def assert_golden_dir(produced: Path, name: str, update: bool, engine_programs: bool = False) -> None:
    """Every file of ``produced`` equals the golden copy, and no file is missing or extra.

    Flattened engine programs (``programs/engine_*``) are left out of fixture goldens unless
    ``engine_programs``: their text is pinned by the sha256 in ``manifest.json`` and in full by the
    engine pack's own golden, so an engine edit does not rewrite every fixture's golden.
    """
    golden = GOLDEN / name

    def skip(rel: str) -> bool:
        return not engine_programs and rel.startswith("programs/engine_")

    if update:
        if golden.exists():
            shutil.rmtree(golden)
        for rel, data in _tree(produced, skip).items():
            (golden / rel).parent.mkdir(parents=True, exist_ok=True)
            (golden / rel).write_bytes(data)
        return
    assert golden.is_dir(), f"no golden for {name}: run pytest --update-goldens"
    got, want = _tree(produced, skip), _tree(golden, skip)
    missing = sorted(set(want) - set(got))
    extra = sorted(set(got) - set(want))
    assert not missing and not extra, f"golden {name}: missing {missing}, extra {extra}"
    for rel in sorted(want):
        if got[rel] != want[rel]:
            diff = "\n".join(
                difflib.unified_diff(
                    want[rel].decode("utf-8", "replace").splitlines(),
                    got[rel].decode("utf-8", "replace").splitlines(),
                    f"golden/{name}/{rel}",
                    f"produced/{rel}",
                    lineterm="",
                    n=2,
                )
            )
            raise AssertionError(f"golden {name}/{rel} differs (pytest --update-goldens to accept):\n{diff[:6000]}")


def no_gl(reason: str):
    """Skip a test that needs a GL driver this machine lacks — or fail it when the run demands the
    GL tests (``ENIGMA_PACK_REQUIRE_GL`` or ``ENIGMA_REQUIRE_GL``, set by ``.ci/run``)."""
    import os

    import pytest

    if os.environ.get("ENIGMA_PACK_REQUIRE_GL") or os.environ.get("ENIGMA_REQUIRE_GL"):
        pytest.fail(f"ENIGMA_PACK_REQUIRE_GL is set, but {reason}")
    pytest.skip(reason)


def flattened_programs(pack: Path, out: Path) -> list[str]:
    """The text of every flattened program file ``enigma-pack build`` writes for ``pack`` (into
    ``out``), in file order; the build must succeed and write at least one."""
    from enigma_pack.build import build_pack

    result = build_pack(pack, out)
    assert result.ok, [d.concise() for d in result.diagnostics]
    texts = [p.read_text(encoding="utf-8") for p in sorted((out / "programs").iterdir())]
    assert texts
    return texts
