"""Turn a pack's boolean options into the option combinations that `enigma-pack lint` compiles.

Three modes: ``default`` (the defaults only), ``exhaustive`` (all ``2**n`` rows, bounded) and
``pairwise`` (a covering array of strength 2: for every two options, each of the four value pairs
occurs in some row). Every mode is deterministic and puts the defaults first.

The pairwise rows come from the constant-weight construction for binary covering arrays
(Kleitman & Spencer, Katona, both 1973) instead of a greedy search: it is as deterministic, never
worse, and needs only ``N`` rows where ``N`` is the least number with ``C(N-1, ceil(N/2)) >= n``,
which is the known optimum for two values per option (8 rows for 20 options, 10 for 100).
"""

from __future__ import annotations

import itertools
import math
from typing import Mapping

MODES = ("default", "exhaustive", "pairwise")


class TooManyCombinations(ValueError):
    """Exhaustive mode would need more rows than the limit allows."""

    def __init__(self, count: int, limit: int) -> None:
        super().__init__(f"exhaustive mode needs {count} combinations, more than the limit of {limit}")
        self.count = count
        self.limit = limit


def combinations(booleans: Mapping[str, bool], mode: str, *, limit: int = 4096) -> list[dict[str, bool]]:
    """The option rows to check, defaults first.

    Args:
        booleans: Option name -> default value.
        mode: ``"default"``, ``"exhaustive"`` or ``"pairwise"``.
        limit: The most rows exhaustive mode may produce.

    Returns:
        Rows as dicts with the option names in sorted order; no two rows are equal.

    Raises:
        TooManyCombinations: (a ValueError) exhaustive mode would exceed ``limit``; the caller
            falls back to pairwise.
        ValueError: ``mode`` is none of the three.

    Examples:
        >>> combinations({"SSAO": True, "BLOOM": False}, "default")
        [{'BLOOM': False, 'SSAO': True}]
        >>> len(combinations({"A": True, "B": True, "C": False}, "exhaustive"))
        8
    """
    names = sorted(booleans)
    defaults = [bool(booleans[n]) for n in names]
    if mode == "default":
        flips: list[tuple[int, ...]] = [()]
    elif mode == "exhaustive":
        count = 1 << len(names)
        if count > limit:
            raise TooManyCombinations(count, limit)
        flips = _exhaustive_flips(len(names))
    elif mode == "pairwise":
        flips = _pairwise_flips(len(names))
    else:
        raise ValueError(f"unknown combination mode {mode!r}; expected one of {', '.join(MODES)}")
    rows = []
    for flipped in flips:
        on = set(flipped)
        rows.append({n: (not v) if i in on else v for i, (n, v) in enumerate(zip(names, defaults))})
    return rows


def changed_from_default(combo: Mapping[str, bool], booleans: Mapping[str, bool]) -> dict[str, bool]:
    """What a row sets differently from the defaults, in name order (for messages and defines).

    A name of the row without a default counts as changed.

    Examples:
        >>> changed_from_default({"BLOOM": True, "SSAO": True}, {"BLOOM": False, "SSAO": True})
        {'BLOOM': True}
    """
    return {n: bool(combo[n]) for n in sorted(combo) if n not in booleans or bool(combo[n]) != bool(booleans[n])}


def describe(changed: Mapping[str, bool]) -> str:
    """The ``-D`` flags that reproduce a row, in name order; empty for the defaults.

    Examples:
        >>> describe({"SSAO": True, "BLOOM": False})
        '-D BLOOM=false -D SSAO=true'
    """
    return " ".join(f"-D {n}={'true' if changed[n] else 'false'}" for n in sorted(changed))


def _exhaustive_flips(n: int) -> list[tuple[int, ...]]:
    # Fewest flips first, so a truncated run still checks each option on its own.
    return [c for k in range(n + 1) for c in itertools.combinations(range(n), k)]


def _pairwise_flips(n: int) -> list[tuple[int, ...]]:
    """Rows of a binary covering array of strength 2, as the option indices each row flips.

    Row 0 flips nothing. Each option gets its own ``w``-element subset of the ``N - 1`` other rows
    and is flipped exactly there. Two options then differ from each other somewhere in both
    directions (distinct subsets of one size), are both flipped somewhere (two ``w``-subsets of
    ``N - 1`` rows with ``2w > N - 1`` intersect) and are both unflipped in row 0. Flipping a
    column relative to its default only permutes its two values, so coverage holds for any defaults.
    """
    if n == 0:
        return [()]
    rows = 2
    while math.comb(rows - 1, -(-rows // 2)) < n:
        rows += 1
    weight = -(-rows // 2)
    subsets = itertools.islice(itertools.combinations(range(rows - 1), weight), n)
    flipped_by_row: list[list[int]] = [[] for _ in range(rows - 1)]
    for option, subset in enumerate(subsets):
        for r in subset:
            flipped_by_row[r].append(option)
    out: list[tuple[int, ...]] = [()]
    seen = {()}
    for flipped in flipped_by_row:
        key = tuple(flipped)
        # A repeated row adds no pair; an empty one repeats the defaults.
        if key not in seen:
            seen.add(key)
            out.append(key)
    return out


__all__ = ["MODES", "TooManyCombinations", "changed_from_default", "combinations", "describe"]
