"""Option combinations for `enigma-pack lint`: default, exhaustive and pairwise rows."""

from __future__ import annotations

import itertools
import math

import pytest

from enigma_pack.lint.combos import (
    TooManyCombinations,
    changed_from_default,
    combinations,
    describe,
)

MODES = ("default", "exhaustive", "pairwise")


def _options(n: int, pattern: str = "alternating") -> dict[str, bool]:
    """``n`` options named so that insertion order differs from sorted order."""
    value = {
        "all-false": lambda i: False,
        "all-true": lambda i: True,
        "alternating": lambda i: i % 2 == 0,
        "thirds": lambda i: i % 3 == 1,
    }[pattern]
    return {f"OPT_{n - i:02d}": value(i) for i in range(n)}


def _uncovered_pairs(rows: list[dict[str, bool]], names: list[str]) -> list[tuple[str, str, bool, bool]]:
    missing = []
    for a, b in itertools.combinations(names, 2):
        seen = {(r[a], r[b]) for r in rows}
        missing += [(a, b, x, y) for x in (False, True) for y in (False, True) if (x, y) not in seen]
    return missing


def _greedy_bound(n: int) -> float:
    return 2 * math.log2(n) * 4 + 4


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("n", [0, 1, 2, 5, 9])
def test_first_row_is_the_defaults(mode, n):
    booleans = _options(n)
    rows = combinations(booleans, mode)
    assert rows[0] == booleans
    assert list(rows[0]) == sorted(booleans)


@pytest.mark.parametrize("n", [0, 1, 4, 12])
def test_default_mode_is_just_the_defaults(n):
    assert combinations(_options(n), "default") == [_options(n)]


@pytest.mark.parametrize("n", range(0, 11))
def test_exhaustive_gives_every_combination_once(n):
    booleans = _options(n, "thirds")
    rows = combinations(booleans, "exhaustive")
    assert len(rows) == 2**n
    assert len({tuple(r.values()) for r in rows}) == 2**n
    assert all(list(r) == sorted(booleans) for r in rows)


def test_exhaustive_orders_rows_by_how_much_they_change():
    booleans = _options(6)
    flips = [len(changed_from_default(r, booleans)) for r in combinations(booleans, "exhaustive")]
    assert flips == sorted(flips)
    assert flips[:7] == [0, 1, 1, 1, 1, 1, 1]


@pytest.mark.parametrize(
    "n, limit, ok",
    [(12, 4096, True), (13, 4096, False), (3, 8, True), (3, 7, False), (0, 1, True)],
    ids=["at-default-limit", "over-default-limit", "at-limit", "over-limit", "none"],
)
def test_exhaustive_limit(n, limit, ok):
    booleans = _options(n)
    if ok:
        assert len(combinations(booleans, "exhaustive", limit=limit)) == 2**n
    else:
        with pytest.raises(ValueError) as info:
            combinations(booleans, "exhaustive", limit=limit)
        assert isinstance(info.value, TooManyCombinations)
        assert info.value.count == 2**n and info.value.limit == limit


@pytest.mark.parametrize("pattern", ["all-false", "all-true", "alternating", "thirds"])
@pytest.mark.parametrize("n", range(2, 21))
def test_pairwise_covers_every_pair(n, pattern):
    booleans = _options(n, pattern)
    rows = combinations(booleans, "pairwise")
    assert rows[0] == booleans
    assert _uncovered_pairs(rows, sorted(booleans)) == []
    assert len({tuple(r.values()) for r in rows}) == len(rows), "rows repeat"
    assert len(rows) <= min(2**n, _greedy_bound(n))


@pytest.mark.parametrize("n", [50, 120])
def test_pairwise_covers_every_pair_for_many_options(n):
    booleans = _options(n)
    rows = combinations(booleans, "pairwise")
    assert _uncovered_pairs(rows, sorted(booleans)) == []
    assert len(rows) <= _greedy_bound(n)


# The least number of rows of any binary pairwise covering array for n options (Kleitman &
# Spencer 1973): the smallest N with C(N-1, ceil(N/2)) >= n. The construction meets it.
OPTIMAL_ROWS = {2: 4, 3: 4, 4: 5, 5: 6, 10: 6, 11: 7, 15: 7, 16: 8, 20: 8, 35: 8, 36: 9, 56: 9, 57: 10, 126: 10}


@pytest.mark.parametrize("n, rows", OPTIMAL_ROWS.items(), ids=[f"n={n}" for n in OPTIMAL_ROWS])
def test_pairwise_row_count_is_optimal(n, rows):
    assert len(combinations(_options(n), "pairwise")) == rows


def test_pairwise_versus_exhaustive_row_counts(capsys):
    table = []
    for n in range(1, 13):
        pair = len(combinations(_options(n), "pairwise"))
        full = len(combinations(_options(n), "exhaustive"))
        assert pair <= full
        table.append(f"n={n:2d} pairwise={pair:2d} exhaustive={full:4d}")
    with capsys.disabled():
        print("\n" + "\n".join(table))
    # From 4 options on, pairwise is strictly smaller.
    assert all(len(combinations(_options(n), "pairwise")) < 2**n for n in range(4, 13))


@pytest.mark.parametrize(
    "booleans, rows",
    [
        ({}, [{}]),
        ({"BLOOM": True}, [{"BLOOM": True}, {"BLOOM": False}]),
        ({"B": False, "A": True}, [{"A": True, "B": False}, {"A": False, "B": True},
                                   {"A": False, "B": False}, {"A": True, "B": True}]),
    ],
    ids=["n=0", "n=1", "n=2"],
)
def test_pairwise_small_cases(booleans, rows):
    assert combinations(booleans, "pairwise") == rows


@pytest.mark.parametrize("mode", MODES)
def test_zero_and_one_option(mode):
    assert combinations({}, mode) == [{}]
    rows = combinations({"SSAO": False}, mode)
    assert rows[0] == {"SSAO": False}
    assert {r["SSAO"] for r in rows} == ({False} if mode == "default" else {False, True})


@pytest.mark.parametrize("mode", MODES)
def test_deterministic_and_independent_of_insertion_order(mode):
    booleans = _options(9)
    reversed_order = dict(reversed(list(booleans.items())))
    first = combinations(booleans, mode)
    assert combinations(booleans, mode) == first
    assert [list(r.items()) for r in combinations(reversed_order, mode)] == [list(r.items()) for r in first]


def test_non_bool_defaults_are_read_as_truth_values():
    rows = combinations({"A": 1, "B": 0}, "exhaustive")
    assert rows[0] == {"A": True, "B": False}
    assert all(type(v) is bool for r in rows for v in r.values())


def test_unknown_mode_is_an_error():
    with pytest.raises(ValueError, match="unknown combination mode 'random'"):
        combinations({"A": True}, "random")


@pytest.mark.parametrize(
    "combo, booleans, changed",
    [
        ({"A": True, "B": False}, {"A": True, "B": False}, {}),
        ({"B": True, "A": False}, {"A": True, "B": False}, {"A": False, "B": True}),
        ({"A": True, "B": True}, {"A": True, "B": False}, {"B": True}),
        ({"A": True, "NEW": False}, {"A": True}, {"NEW": False}),
    ],
    ids=["defaults", "both", "one", "unknown-name"],
)
def test_changed_from_default(combo, booleans, changed):
    got = changed_from_default(combo, booleans)
    assert got == changed and list(got) == sorted(changed)


@pytest.mark.parametrize(
    "changed, text",
    [
        ({}, ""),
        ({"SSAO": True}, "-D SSAO=true"),
        ({"SSAO": True, "BLOOM": False}, "-D BLOOM=false -D SSAO=true"),
    ],
    ids=["none", "one", "sorted"],
)
def test_describe(changed, text):
    assert describe(changed) == text


def test_rows_and_descriptions_round_trip():
    booleans = _options(7)
    for row in combinations(booleans, "pairwise"):
        flags = describe(changed_from_default(row, booleans)).split()
        rebuilt = dict(booleans)
        for flag in flags[1::2]:
            name, value = flag.split("=")
            rebuilt[name] = value == "true"
        assert rebuilt == row
