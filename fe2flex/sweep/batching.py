"""How many runs a task of a sweep holds (fe2flex.sweep.execute).

A Dask task costs a fixed overhead on top of its runs (scheduling, the
results' trip back to the client, the file write: ~10-20 ms of CPU measured by
benchmarks/bench_sweep.py on this machine, more across a network), so a task
of one short run is mostly overhead. Given no size, the batcher starts with one
run per task, learns the runs' own wall time from the results (the median of
what the workers timed, which a worker's first run, loading numba's kernels,
does not move), and sizes each later task to last about TASK_SECONDS: the
overhead is then a few per cent of the task whatever the run length. Near the
end a task takes at most an even share of what is left per task slot (but no
less than a quarter of TASK_SECONDS), so the workers finish together; a task's histories stay under HISTORY_BYTES (its
results are held whole on the worker and in flight).
"""
from __future__ import annotations

import math

import numpy as np

from .runner import DONE

#: s: the wall time an automatic task aims at (a 20 ms overhead is 2 % of it)
TASK_SECONDS = 1.0
#: the smallest task near the end, as a fraction of TASK_SECONDS (an even share of
#: what is left halves at each task: without a floor the last tasks are single runs,
#: each paying the whole overhead)
TAIL_FRACTION = 0.25
#: runs per task at most when the size is automatic (a batch is retried whole)
MAX_AUTO_BATCH = 1024
#: bytes of histories a task's results may hold at most
HISTORY_BYTES = 64 << 20


class Batcher:
    """The pending runs (indices, in order) cut into tasks: ``take(slots)`` the
    next task's indices (None when none are left), ``learn(results)`` the wall
    times of finished runs. fixed: runs per task (0: automatic, module
    docstring); history_bytes: bytes of histories one run keeps."""

    def __init__(self, pending, fixed: int = 0, history_bytes: int = 0):
        self.pending = np.asarray(pending, dtype=np.int64)
        self.next = 0
        self.fixed = int(fixed)
        self.cap = max(1, min(MAX_AUTO_BATCH, HISTORY_BYTES // history_bytes if history_bytes else MAX_AUTO_BATCH))
        self.walls: list[float] = []
        self.largest = 0

    @property
    def left(self) -> int:
        return len(self.pending) - self.next

    def learn(self, results) -> None:
        self.walls.extend(r.wall for r in results if r.status == DONE and r.wall > 0)

    def size(self, slots: int) -> int:
        """Runs of the next task, with ``slots`` task slots (workers x tasks kept in flight each)."""
        if self.fixed:
            return self.fixed
        if not self.walls:
            return 1
        by_time = math.ceil(TASK_SECONDS / max(float(np.median(self.walls)), 1e-6))
        share = max(math.ceil(self.left / max(1, slots)), math.ceil(by_time * TAIL_FRACTION))
        return max(1, min(by_time, share, self.cap))

    def take(self, slots: int) -> np.ndarray | None:
        if self.left <= 0:
            return None
        n = self.size(slots)
        idx = self.pending[self.next:self.next + n]
        self.next += len(idx)
        self.largest = max(self.largest, len(idx))
        return idx
