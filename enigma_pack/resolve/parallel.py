"""Flatten a large pack's stages on every core before the plan asks for them.

The plan asks for programs one at a time (the fallback chain decides which files a pass uses), so
the stages are flattened lazily, in one process. For a pack with many stages that work dominates the
build and is independent per stage, so :func:`prefetch` flattens every stage the plan may ask for
in forked worker processes, while the resolver reads the properties files and plans the passes; the
build cache takes each result as if it had flattened the stage itself, waiting for it if it is still
in flight (its diagnostics are replayed at that moment, so a stage the plan never uses reports
nothing). The output is byte-for-byte the same.

Whether it pays is decided from measurement (``benchmarks/bench_build.py``): a worker costs a fork
and sending its results back, so the pool is used only for at least :data:`MIN_STAGES` stages to
flatten and on a machine with more than one core; ``$ENIGMA_PACK_JOBS`` sets the number of workers
(``1``: always in-process). A ``watch`` rebuild of fewer than half the stages stays in-process:
the include-subtree memo it keeps between rebuilds makes that faster than two fresh workers. Fork
is required (the workers inherit the include graph and the option
edits instead of receiving them); where the platform has none, nothing changes.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence

from ..core.diagnostics import Diagnostics

#: Below this many stages to flatten the pool costs more than it saves (measured: Photon's ~70
#: stages gain ~0.3 s on two cores, ten stages lose).
MIN_STAGES = 24

# The work of the current prefetch, inherited by the forked workers (never pickled).
_JOBS: Sequence[tuple] = ()
_FLATTEN: Callable | None = None


def workers(stages: int) -> int:
    """How many worker processes to use for ``stages`` stages (1: flatten in-process)."""
    env = os.environ.get("ENIGMA_PACK_JOBS", "")
    try:
        wanted = int(env) if env else (os.cpu_count() or 1)
    except ValueError:
        wanted = os.cpu_count() or 1
    if wanted <= 1 or (not env and stages < MIN_STAGES):
        return 1
    if "fork" not in multiprocessing.get_all_start_methods():
        return 1
    return max(1, min(wanted, stages // 4 or 1))


def _run(index: int) -> tuple:
    job = _JOBS[index]
    local = Diagnostics()
    value = _FLATTEN(job, local)
    return index, value, list(local)


class Prefetch:
    """Stages being flattened by worker processes while the resolver goes on with the rest.

    Results arrive in any order; :meth:`wait_for` takes them in until the one asked for is there
    (the build cache calls it on a miss). :meth:`close` ends the workers (unused results dropped).
    """

    def __init__(self, cache, keys: set, pool, results) -> None:
        self.cache = cache
        self.keys = keys
        self._pool = pool
        self._results = results

    def wait_for(self, key) -> None:
        """Take in results until ``key``'s is in ``cache.prefetched`` (or every result is in)."""
        if key not in self.keys:
            return
        while key not in self.cache.prefetched and self._results is not None:
            try:
                index, value, items = next(self._results)
            except StopIteration:
                self.close()
                return
            self.cache.prefetched[_JOBS[index][0]] = (value, items)

    def close(self) -> None:
        global _JOBS, _FLATTEN
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()
            self._pool = None
        self._results = None
        self.keys = set()
        _JOBS, _FLATTEN = (), None


def prefetch(cache, jobs: Sequence[tuple], flatten: Callable) -> Prefetch | None:
    """Start flattening ``jobs`` (``(key, *args)`` tuples) that ``cache`` cannot answer, in worker
    processes; ``flatten(job, diags)`` does one job. None when it does not pay (see the module).

    The returned :class:`Prefetch` is also set as ``cache.pending``, so the cache waits for a
    stage in flight instead of flattening it again.
    """
    global _JOBS, _FLATTEN
    todo = [job for job in jobs if not cache.answers(job[0])]
    if cache.incremental and 2 * len(todo) < len(jobs):
        # A rebuild of a few stages (a header edited under `watch`): here, the subtree memo kept
        # from the builds before replays most of them, and keeps what it records for the next.
        return None
    n = workers(len(todo))
    if n <= 1:
        return None
    _JOBS, _FLATTEN = todo, flatten
    pool = multiprocessing.get_context("fork").Pool(n)
    # Small chunks keep both workers busy to the end (the stages' costs are unknown before).
    results = pool.imap_unordered(_run, range(len(todo)), chunksize=2)
    pending = Prefetch(cache, {job[0] for job in todo}, pool, results)
    cache.pending = pending
    return pending
