"""The tasks a sweep cuts its pending runs into (fe2flex/sweep/batching.py):
every pending run in exactly one task, in order; automatic tasks sized to last
about TASK_SECONDS by the median of the runs' own wall times, never more than
an even share of what is left per task slot, nor histories beyond
HISTORY_BYTES."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fe2flex.sweep.batching import HISTORY_BYTES, MAX_AUTO_BATCH, TAIL_FRACTION, TASK_SECONDS, Batcher
from fe2flex.sweep.runner import DONE, FAILED, RunResult


def results(walls, status=DONE):
    return [RunResult(i, status, np.zeros(0), {}, w, 0) for i, w in enumerate(walls)]


@settings(max_examples=60, deadline=None)
@given(pending=st.lists(st.integers(0, 10_000), unique=True, max_size=300).map(sorted),
       fixed=st.integers(0, 7), slots=st.integers(1, 9),
       walls=st.lists(st.floats(1e-4, 3.0), min_size=1, max_size=5))
def test_every_pending_run_is_in_exactly_one_task_in_order(pending, fixed, slots, walls):
    b = Batcher(pending, fixed)
    tasks = []
    while (idx := b.take(slots)) is not None:
        assert len(idx) >= 1 and (not fixed or len(idx) <= fixed)
        tasks.append(idx)
        b.learn(results(walls))
    assert np.concatenate(tasks).tolist() == pending if pending else tasks == []
    assert b.left == 0 and b.largest == max((len(t) for t in tasks), default=0)


def test_an_automatic_task_holds_one_run_until_a_run_is_timed_then_about_task_seconds_of_them():
    b = Batcher(np.arange(100_000))
    assert len(b.take(4)) == 1
    b.learn(results([0.02, 0.03, 5.0]))           # a worker's first run (numba's kernels loading) is an outlier
    assert len(b.take(4)) == math.ceil(TASK_SECONDS / 0.03)
    b.learn(results([9.0] * 10, status=FAILED))   # failed runs say nothing of a run's cost
    assert len(b.take(4)) == math.ceil(TASK_SECONDS / 0.03)
    b.learn(results([20.0] * 10))                 # 20 s runs: one per task
    assert len(b.take(4)) == 1


def test_near_the_end_a_task_takes_an_even_share_of_what_is_left_per_slot_down_to_a_quarter_second():
    b = Batcher(np.arange(1000))
    b.take(4)
    b.learn(results([0.01]))                      # 100 runs make a second: 999 left, 4 slots
    sizes = []
    while (idx := b.take(4)) is not None:
        sizes.append(len(idx))
    floor = math.ceil(TAIL_FRACTION * TASK_SECONDS / 0.01)
    assert sizes[:7] == [100] * 7 and sizes[7] == math.ceil((999 - 700) / 4)    # then an even share per slot
    assert sizes == sorted(sizes, reverse=True) and sum(sizes) == 999
    assert min(sizes[:-1]) == floor and sizes[-1] <= floor                       # no single-run tail


def test_tiny_runs_stop_at_the_largest_automatic_task_and_histories_at_their_byte_budget():
    b = Batcher(np.arange(10 ** 6))
    b.learn(results([1e-7]))
    assert len(b.take(1)) == MAX_AUTO_BATCH
    run_bytes = 8 * 1000 * 12 * 100                 # 1000 samples of 1200 values, float64
    b = Batcher(np.arange(10 ** 6), history_bytes=run_bytes)
    b.learn(results([1e-7]))
    assert len(b.take(1)) == HISTORY_BYTES // run_bytes
    b = Batcher(np.arange(10 ** 6), history_bytes=10 * HISTORY_BYTES)
    b.learn(results([1e-7]))
    assert len(b.take(1)) == 1
