"""Golden-file helpers: compare a produced folder with ``tests/golden/<name>/`` and explain the diff."""

from __future__ import annotations

import difflib
import shutil
from pathlib import Path

GOLDEN = Path(__file__).resolve().parent / "golden"


def _tree(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def assert_golden_dir(produced: Path, name: str, update: bool) -> None:
    """Every file of ``produced`` equals the golden copy, and no file is missing or extra."""
    golden = GOLDEN / name
    if update:
        if golden.exists():
            shutil.rmtree(golden)
        shutil.copytree(produced, golden)
        return
    assert golden.is_dir(), f"no golden for {name}: run pytest --update-goldens"
    got, want = _tree(produced), _tree(golden)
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
