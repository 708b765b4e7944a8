"""The long fuzzing profile: every target of `tests/fuzz_targets.py` with many examples, printed as
a table (examples run, failures, the first failing input, seconds). Asserts nothing; a failure is
a crash to fix and then keep as a fixture in `tests/test_fuzz.py`.

    python3 benchmarks/fuzz.py [--examples 10000] [--target NAME …] [--seed N]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))


import click  # noqa: E402
from hypothesis import HealthCheck, given, seed, settings  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402


@click.command()
@click.option("--examples", type=click.IntRange(1, 10**7), default=10000, show_default=True)
@click.option("--target", "targets", multiple=True, help="Only these targets (default: all).")
@click.option("--seed", "seed_value", type=int, default=0, show_default=True)
def main(examples, targets, seed_value) -> None:
    from fuzz_targets import TARGETS

    table = Table(title=f"Fuzzing: {examples} examples per target (seed {seed_value})")
    for col in ("target", "examples", "failures", "first failing input", "s", "slowest example s"):
        table.add_column(col, justify="left" if col in ("target", "first failing input") else "right")
    for name, (strategy, check) in TARGETS.items():
        if targets and name not in targets:
            continue
        count = [0]
        slowest = [0.0]  # "never a hang": the longest one example took
        failure: list[str] = []

        @seed(seed_value)
        @settings(max_examples=examples, deadline=None, database=None, report_multiple_bugs=False,
                  suppress_health_check=list(HealthCheck))
        @given(strategy)
        def run(value):
            count[0] += 1
            t0 = time.perf_counter()
            try:
                check(value)
            finally:
                slowest[0] = max(slowest[0], time.perf_counter() - t0)

        start = time.perf_counter()
        try:
            run()
        except Exception as exc:  # noqa: BLE001 - a crash is the finding: report it, go on
            failure.append(f"{type(exc).__name__}: {str(exc).splitlines()[0][:60] if str(exc) else ''}")
        row = (name, str(count[0]), str(len(failure)), failure[0] if failure else "-",
               f"{time.perf_counter() - start:.0f}", f"{slowest[0]:.2f}")
        table.add_row(*row)
        print(" | ".join(row), file=sys.stderr, flush=True)  # each target as it ends (a long run may be cut)
    Console(width=160).print(table)


if __name__ == "__main__":
    main()
