"""A sweep executed: on Dask (a LocalCluster of one single-threaded worker
process per core when no scheduler is given, or the user's cluster at
``scheduler``), or serially in this process (``workers=0``), the results written
by this process alone (fe2flex.h5.sweep) as batches finish.

Nothing is lost: each worker holds the Payload once (scattered to every worker;
a worker restarted by its nanny fetches it again) and loads numba's kernels on
its first run; a task whose worker dies is run again elsewhere by the scheduler
(distributed's ``allowed-failures``, 3 by default); a result is written under its
run's index, once (a duplicate, were the scheduler ever to deliver one, is
ignored), and a run counts as done only after its data is flushed. Ctrl-C
cancels the tasks and raises Interrupted; the results file then holds every run
finished so far, and the same command computes only the others (a file from
another spec, scenario or model is refused, or started over with ``restart``).
"""
from __future__ import annotations

import logging
import os
import signal
import threading
import time as _time
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import Fe2flexError, Interrupted, ParameterError
from .batching import Batcher
from .runner import Payload, run_batch

#: tasks kept in flight per worker: one running, one waiting on it (no idle gap
#: while a result travels back and the next task is submitted)
IN_FLIGHT_PER_WORKER = 2
#: s between two looks at the cluster's worker count (a user's cluster may grow or shrink)
WORKER_COUNT_EVERY = 5.0


@dataclass
class SweepOutcome:
    """What one invocation did: runs in the sweep, computed now, already done
    before, failed (over the whole file), session number, workers, batch (the
    most runs a task held), wall s."""

    runs: int
    computed: int
    already: int
    failed: int
    session: int
    workers: int
    batch: int
    wall: float
    duplicates: int = 0

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def results_header(plan) -> dict:
    """The root attributes of the results file of ``plan``."""
    spec = plan.spec
    return {"source": spec.source, "spec": spec.text, "spec_hash": plan.digest, "model": str(spec.model),
            "model_sha256": plan.model_sha256, "scenario": plan.scenario_text,
            "scenario_path": "" if spec.scenario is None else str(spec.scenario), "sampling": spec.sampling,
            "seed": str(spec.seed)}


def prepare_results(plan, path, restart: bool = False) -> bool:
    """Create the results file of ``plan`` at ``path``, or check that the one
    there is this sweep's; True when an existing file is resumed."""
    from ..h5.sweep import create_results, results_attrs
    path = Path(path)
    if path.exists() and not restart:
        attrs = results_attrs(path)
        if attrs.get("spec_hash") != plan.digest:
            raise Fe2flexError(f"{path}: holds another sweep's results (its spec, scenario or model file differ "
                               "from this one's): give another output, or --restart to start it over")
        return True
    create_results(path, results_header(plan),
                   [(p.name, p.units, f"{p.kind} of {p.name}") for p in plan.parameters], plan.values,
                   [(m.name, m.units, m.description) for m in plan.metrics],
                   [(h, u, s) for h, u, s in plan.histories], plan.history_times)
    return False


def run_sweep(plan, path, *, workers: int | None = None, scheduler: str | None = None, client=None,
              batch: int | None = None, restart: bool = False, progress=None, on_batch=None) -> SweepOutcome:
    """Run every pending run of ``plan`` and write it to the results file at
    ``path`` (module docstring). workers: worker processes of the LocalCluster
    (None: one per core; 0: no Dask, a serial loop here); scheduler: the address
    of a running Dask scheduler ("tcp://HOST:8786"); client: a distributed.Client
    to use (neither started nor closed here); batch: runs per task (None or 0:
    the spec's, else automatic: fe2flex.sweep.batching); progress(done, total): after each batch;
    on_batch(outcome): likewise, after the batch is on disk."""
    from ..h5.sweep import FAILED, PENDING, ResultsWriter
    if workers is not None and workers < 0:
        raise ParameterError("workers", f"{workers}: expected 0 (serial) or more")
    if batch is not None and batch < 0:
        raise ParameterError("batch", f"{batch}: expected a number of runs >= 1 (0: automatic)")
    prepare_results(plan, path, restart)
    t0 = _time.perf_counter()
    with ResultsWriter(path) as out:
        status = out.status()
        pending = np.flatnonzero(status == PENDING)
        serial = workers == 0 and client is None and scheduler is None
        batcher = Batcher(pending, batch or plan.spec.batch, history_bytes(plan))
        outcome = SweepOutcome(plan.runs, 0, plan.runs - len(pending), int(np.sum(status == FAILED)), out.session,
                               0 if serial else (workers or os.cpu_count() or 1), 0, 0.0)
        written = np.zeros(plan.runs, dtype=bool)
        written[status != PENDING] = True

        def record(results) -> None:
            fresh = [r for r in results if not written[r.index]]
            outcome.duplicates += len(results) - len(fresh)
            out.write(fresh)
            for r in fresh:
                written[r.index] = True
            batcher.learn(fresh)
            outcome.computed += len(fresh)
            outcome.failed += sum(r.status == FAILED for r in fresh)
            outcome.batch = batcher.largest
            outcome.wall = _time.perf_counter() - t0
            if progress is not None:
                progress(outcome.already + outcome.computed, plan.runs)
            if on_batch is not None:
                on_batch(outcome)

        try:
            if not batcher.left:
                pass
            elif serial:
                payload = Payload.of(plan)
                while (idx := batcher.take(1)) is not None:
                    record(run_batch(payload, idx, plan.values[idx]))
            else:
                outcome.workers = _on_dask(plan, batcher, record, workers, scheduler, client)
        except KeyboardInterrupt:
            done = int(np.sum(out.status() != PENDING))     # the file's word: what is on disk is done
            raise Interrupted(None, f"interrupted: {done} of {plan.runs} runs done (in {path}); the same command "
                              "computes the rest") from None
        outcome.batch = batcher.largest
        outcome.wall = _time.perf_counter() - t0
    return outcome


def history_bytes(plan) -> int:
    """Bytes of histories one run of ``plan`` keeps."""
    nh = len(plan.history_times)
    return int(sum(8 * nh * int(np.prod(shape, dtype=np.int64)) for _, _, shape in plan.histories))


def _on_dask(plan, batcher, record, workers, scheduler, client) -> int:
    """Run the batcher's tasks on Dask, IN_FLIGHT_PER_WORKER tasks in flight per
    worker (the batcher sizes each from the runs finished so far), each task's
    results gathered as it finishes; returns the number of workers."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise Fe2flexError("fe2flex sweep runs on Dask: pip install 'fe2flex[sweep]' (or run serially with "
                           "--workers 0)") from None
    own, cluster = client is None, None
    if own:
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=30)
            except (OSError, TimeoutError) as e:
                raise Fe2flexError(f"--scheduler {scheduler}: cannot connect ({e})") from None
        else:
            cluster = local_cluster(workers or os.cpu_count() or 1)
            client = Client(cluster)
    flight = {}                   # the tasks submitted and not yet recorded: future -> its runs
    try:
        n = _worker_count(client)
        payload = client.scatter(Payload.of(plan), broadcast=True, hash=False)
        # one key per task of this invocation: never the key of another sweep's or session's task
        tag = f"fe2flex-sweep-{plan.digest[:12]}-{uuid.uuid4().hex[:8]}"
        done = as_completed(loop=client.loop, with_results=True, raise_errors=False)

        def top_up(slots: int) -> None:
            while len(flight) < slots and (idx := batcher.take(slots)) is not None:
                fut = client.submit(run_batch, payload, idx, plan.values[idx], key=f"{tag}-{idx[0]}", pure=False)
                flight[fut] = idx
                done.add(fut)

        counted = _time.monotonic()
        top_up(IN_FLIGHT_PER_WORKER * max(n, 1))
        for fut, results in done:
            idx = flight.pop(fut)
            if isinstance(results, BaseException):
                if type(results).__name__ == "KilledWorker":
                    raise Fe2flexError(f"the runs from {idx[0]} on killed their worker {_allowed_failures()} times "
                                       f"(out of memory?): {results}") from None
                raise results
            record(results)
            fut.release()
            if _time.monotonic() - counted > WORKER_COUNT_EVERY:
                n, counted = _worker_count(client), _time.monotonic()
            top_up(IN_FLIGHT_PER_WORKER * max(n, 1))
        return n
    finally:
        if flight:
            client.cancel(list(flight))
        if own:
            client.close()
            if cluster is not None:
                cluster.close()


#: Dask settings of the LocalCluster: no statistical profiler (a thread sampling
#: each worker's stack every 10 ms: CPU taken from the runs for a profile no one reads),
#: and the event loops' health check, system monitor and nanny's memory check woken less
#: often (20 ms, 0.5 s, 0.1 s by default: an idle 2-worker cluster took 100 ms of CPU per
#: second, 25 ms with these, measured with psutil)
LOCAL_CONFIG = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "200ms",
                "distributed.admin.system-monitor.interval": "2s",
                "distributed.worker.memory.monitor-interval": "1s"}


def local_cluster(n: int):
    """A LocalCluster of ``n`` single-threaded worker processes (LOCAL_CONFIG)
    that ignore SIGINT: a Ctrl-C at the terminal reaches the whole process
    group, and the client alone decides what it means (cancel, close, exit 130).
    The processes inherit the ignored signal (it survives exec, and Python keeps it)."""
    import dask
    from distributed import LocalCluster
    main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        with dask.config.set(LOCAL_CONFIG):
            return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                                silence_logs=logging.ERROR)
    finally:
        if main:
            signal.signal(signal.SIGINT, old)


def _worker_count(client) -> int:
    try:
        return len(client.scheduler_info(n_workers=-1)["workers"])
    except TypeError:        # distributed before n_workers: every worker is listed
        return len(client.scheduler_info()["workers"])


def _allowed_failures() -> int:
    import dask
    return int(dask.config.get("distributed.scheduler.allowed-failures"))
