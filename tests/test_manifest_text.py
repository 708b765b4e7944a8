"""`core.manifest.dumps` writes exactly the text of ``json.dumps(indent=2, ensure_ascii=False)``
(it exists only to be faster), and `normalise` gives the plain sorted data the manifest holds."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import _default, dumps, normalise

REPO = Path(__file__).resolve().parent.parent


def reference(data: dict) -> str:
    ordered = {"schema_version": data["schema_version"]}
    ordered.update((k, data[k]) for k in sorted(data) if k != "schema_version")
    return json.dumps(ordered, indent=2, sort_keys=False, ensure_ascii=False, default=_default) + "\n"


TRICKY = {
    "schema_version": "1",
    "strings": ["", "é\u2028\"\\\n\t\x01", "ascii", "𝄞"],
    "numbers": [0, -1, 2**70, 0.1, -0.0, 1e300, 5e-324, math.inf, -math.inf, math.nan],
    "mixed": [1, "a", None, True, False, 1.5, [], {}, [[]], {"k": ()}],
    "tuples": (1, (2, 3), ("x",)),
    "sets": {3, 1, 2},
    "keys": {"b": 1, 2: "int", 1.5: "float", True: "bool", None: "none"},
    "bools_only": [True, False],
    "nested": {"z": {"y": [{"x": [1, 2, [3, [4]]]}]}},
    "segments": [[1, 0, 1], [3, 2, 5]],
}


def test_dumps_equals_the_standard_library_on_tricky_values():
    assert dumps(TRICKY) == reference(TRICKY)


@pytest.mark.parametrize("pack", [REPO / "packs" / "EnigmaDefault", REPO / "packs" / "engine",
                                  REPO / "tests" / "packs" / "iris_every"], ids=lambda p: p.name)
def test_dumps_equals_the_standard_library_on_built_manifests(pack, tmp_path):
    result = build_pack(pack, None, persist=False)
    assert result.ok
    data = result.manifest.data
    assert dumps(data) == reference(data)
    assert json.loads(dumps(data)) == data


def test_normalise_is_the_json_round_trip_with_keys_sorted_everywhere():
    data = {"b": (1, {3, 2}), "a": {"d": 1, 2: None, "c": [{"z": 1, "y": 2}]}}
    out = normalise(data)
    assert out == {"a": {"2": None, "c": [{"y": 2, "z": 1}], "d": 1}, "b": [1, [2, 3]]}
    assert list(out) == ["a", "b"] and list(out["a"]) == ["2", "c", "d"] and list(out["a"]["c"][0]) == ["y", "z"]
