"""U, the unit the benchmark tables give times in: one run of
``python3 -c 'sum(i*i for i in range(10**7))'`` (min of 3), measured in the same run as the timings,
so numbers taken on different days and under other loads compare."""

from __future__ import annotations

import subprocess
import sys
import time


def measure_u(runs: int = 3) -> float:
    """Seconds of the U loop in a fresh interpreter, the minimum of ``runs``."""
    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "sum(i*i for i in range(10**7))"], check=True)
        best = min(best, time.perf_counter() - t0)
    return best
