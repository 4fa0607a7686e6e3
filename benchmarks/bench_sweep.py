"""Throughput of `fe2flex sweep` (issue 12): runs per second on Dask with 1 and 2
LocalCluster workers against the serial loop in one process (the same runs, the
same results file written), for 1 s and 20 s runs of the CalculiX bus with four
VSCMGs (the demo bus's open-loop slew, its density, frequencies and initial
rate dispersed); and the per-task overhead, the figure that decides scaling on a cluster.

Measured side by side: for each run length, the serial loop and the two
clusters take turns within each repeat (the best of the repeats is reported), on
the clusters `fe2flex sweep` starts (fe2flex.sweep.execute.local_cluster),
started and warmed (every worker has loaded numba's kernels) before any timing.

Two kinds of figures. Wall time: runs per second and the ratios, what a user
sees now. CPU time, of every process involved (the client, with the cluster's
scheduler and nannies in it, and the worker processes, by psutil): what a run
costs on each route, whatever the load. Why both: on a machine shared by other
sessions, Linux's autogroup scheduler (/proc/sys/kernel/sched_autogroup_enabled)
gives each session one fair share of the cores, so two worker processes of one
session get no more CPU than one serial process did, and the wall ratio under
load says little about two idle cores. The column "on 2 idle cores (from CPU)",
2 x (serial CPU per run) / (2-worker CPU per run), is what two idle cores give
if the two workers keep them busy: the estimate to read when the machine is
busy; the wall ratio is the measurement to read when it is quiet (see the load
printed before and after). The clusters' idle background (event-loop ticks,
heartbeats; measured with every cluster idle, printed last) runs for as long as
a sweep takes, so a loaded machine's long walls would charge it several times
over: the estimate takes it off each route's CPU over the wall measured and puts
one 2-worker cluster's back over the wall two idle cores would take.

"2 workers busy": the runs' own wall times (each run times itself on the
worker, /runs/wall_time) summed over 2 x the sweep's wall time, the share of
the sweep during which a worker had a run to do; "runs per task": the largest
task the automatic batch made (fe2flex.sweep.batching).

Per-task overhead: the same 1 s runs as one task each and as a single task on
one worker; CPU per task = (CPU of the first - CPU of the second) / (tasks - 1):
what a task costs on top of its runs (scheduling, the payload's reference,
results back to the client and into the file), the figure that decides how
many runs a task needs on a cluster; and the wall time per task beyond its
runs' own. Then the same runs with the automatic batch against the single
task: the overhead per run a user gets, as a share of a 1 s run; and the
cluster's fixed cost of a sweep (the single task on one worker against the
serial loop, CPU: the scattered payload, the file, the cluster's idle ticks).

    python benchmarks/bench_sweep.py                 # the README's table (a few minutes)
    python benchmarks/bench_sweep.py --quick         # fewer runs, one repeat
"""
from __future__ import annotations

import argparse
import logging
import os
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# the checkout's fe2flex (the workers are spawned with this sys.path too)
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

SPEC = """
[sweep]
model = "bus.h5"
scenario = "scenario-{duration}.toml"
runs = {runs}
seed = 1

[[dispersion]]
parameter = "structure.mass"
distribution = "normal"
mean = 1.0
sigma = 0.03

[[dispersion]]
parameter = "modes.frequency"
distribution = "uniform"
low = 0.95
high = 1.05

[[dispersion]]
parameter = "initial.omega"
distribution = "normal"
mean = 0.0
sigma = 0.002

[execution]
batch = {batch}
"""


def _scenario(duration: float) -> str:
    """The demo bus's open-loop slew (fe2flex/data/demo/slew.toml: gimbal
    acceleration tables over 12 s, wheels at 300 rad/s), cut at ``duration`` s."""
    from fe2flex.cli.demo import bus_sample
    text = bus_sample()[1].read_text()
    return re.sub(r"(?m)^duration = .*$", f"duration = {duration!r}", text)


def _plan(folder: Path, duration: float, runs: int, batch: int = 0, tag: str = ""):
    from fe2flex.sweep.spec import load_plan
    (folder / f"scenario-{duration:g}.toml").write_text(_scenario(duration))
    spec = folder / f"sweep-{duration:g}-{runs}-{batch}{tag}.toml"
    spec.write_text(SPEC.format(duration=f"{duration:g}", runs=runs, batch=batch))
    return load_plan(spec)


def _cluster(n: int):
    """The LocalCluster `fe2flex sweep` starts, with ``n`` workers, and its client."""
    from distributed import Client
    from fe2flex.sweep.execute import local_cluster
    logging.getLogger("distributed").setLevel(logging.ERROR)     # the nannies' INFO lines when closing
    cluster = local_cluster(n)
    return cluster, Client(cluster)


def _cpu(client) -> float:
    """CPU seconds used so far by this process (the client, and a LocalCluster's
    scheduler and nannies, which run in it) and by the worker processes."""
    import psutil
    total = sum(psutil.Process().cpu_times()[:2])
    if client is not None:
        for pid in client.run(os.getpid).values():
            total += sum(psutil.Process(pid).cpu_times()[:2])
    return total


def _background(clusters, seconds: float = 5.0) -> tuple[float, float]:
    """(this process, one worker process): CPU s per s with every cluster idle:
    the ticks of the event loops, the heartbeats (this process holds both
    clusters' schedulers and nannies)."""
    import psutil
    workers = [psutil.Process(pid) for _, client in clusters.values() for pid in client.run(os.getpid).values()]
    me = psutil.Process()
    cpu = lambda p: sum(p.cpu_times()[:2])  # noqa: E731
    a, aw = cpu(me), [cpu(w) for w in workers]
    time.sleep(seconds)
    return (cpu(me) - a) / seconds, float(np.mean([cpu(w) - x for w, x in zip(workers, aw)])) / seconds


def _timed(plan, path: Path, client=None, **kw) -> tuple[float, float, float, int, float]:
    """(wall s, CPU s of every process involved, busy: the runs' own wall time
    summed over the sweep's wall time, largest task in runs, CPU s of this
    process alone) of one sweep of ``plan``."""
    import psutil
    me = psutil.Process()
    m0 = sum(me.cpu_times()[:2])
    from fe2flex.h5.sweep import read_results
    from fe2flex.sweep.execute import run_sweep
    if path.exists():
        path.unlink()
    c0 = _cpu(client)
    t0 = time.perf_counter()
    out = run_sweep(plan, path, client=client, **kw)
    wall = time.perf_counter() - t0
    cpu = _cpu(client) - c0
    assert out.computed == plan.runs
    mine = sum(me.cpu_times()[:2]) - m0
    inside = float(np.sum(read_results(path, histories=False).wall_time))
    return wall, cpu, inside / wall, out.batch, mine


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer runs and one repeat (a smoke test of the script)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    from fe2flex.cli.demo import bus_sample, demo_model
    from fe2flex.h5.sweep import read_results
    repeat = 1 if args.quick else args.repeat
    # enough runs that a sweep's fixed cost (~0.1 s of CPU: the payload scattered, the file) is a few per
    # cent of it: a 1 s run of the bus is ~10 ms, a 20 s run ~0.1 s
    runs = {1.0: 40 if args.quick else 600, 20.0: 8 if args.quick else 80}
    load0 = os.getloadavg()
    print(f"load average before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        demo_model(bus_sample()[0]).save(d / "bus.h5")
        clusters = {n: _cluster(n) for n in (1, 2)}
        try:
            warm = _plan(d, 0.2, 8, tag="-warm")
            for n, (_, client) in clusters.items():       # every worker loads numba's kernels now
                _timed(warm, d / f"warm-{n}.h5", client=client, batch=1)
            _timed(warm, d / "warm-0.h5", workers=0)
            bg_client, bg_worker = _background(clusters, 2.0 if args.quick else 5.0)
            rows = []
            for duration, n_runs in runs.items():
                plan = _plan(d, duration, n_runs)
                best = {k: (np.inf, np.inf, 0.0, 0, 0.0) for k in ("serial", 1, 2)}
                for _ in range(repeat):
                    best["serial"] = min(best["serial"], _timed(plan, d / "serial.h5", workers=0))
                    for n, (_, client) in clusters.items():
                        best[n] = min(best[n], _timed(plan, d / f"dask-{n}.h5", client=client))
                per_run = float(np.median(read_results(d / "serial.h5", histories=False).wall_time))
                rows.append((duration, n_runs, per_run, best))
            # per-task overhead: one run per task on one worker, against the same runs in one task
            n1 = 20 if args.quick else 200
            one = _plan(d, 1.0, n1, batch=1, tag="-b1")
            whole = _plan(d, 1.0, n1, batch=n1, tag="-bn")
            _, client = clusters[1]
            auto = _plan(d, 1.0, n1, tag="-auto")
            walls, cpus, autos, fixed = [], [], [], []
            for _ in range(repeat):
                w1, c1, busy1, _, _ = _timed(one, d / "b1.h5", client=client, batch=1)
                inside = busy1 * w1
                _, cn, _, _, mn = _timed(whole, d / "bn.h5", client=client, batch=n1)
                _, ca, _, size, ma = _timed(auto, d / "ba.h5", client=client)
                _, cs, _, _, _ = _timed(whole, d / "bs.h5", workers=0)
                walls.append((w1 - inside) / n1)
                cpus.append((c1 - cn) / (n1 - 1))
                autos.append(((ca - cn) / n1, size, (ma - mn) / n1))
                fixed.append(cn - cs)
            serial_cpu_1s = rows[0][3]["serial"][1] / rows[0][1]
        finally:
            for cluster, client in clusters.values():
                client.close()
                cluster.close()
    load1 = os.getloadavg()
    print()
    print("| run | runs | one run s (serial) | serial runs/s | 1 worker runs/s | 2 workers runs/s "
          "| 1 worker / serial | 2 workers / serial | CPU ms per run: serial, 1 worker, 2 workers "
          "| 2 workers / serial on 2 idle cores (from CPU) | 2 workers busy | runs per task (2 workers) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for duration, n_runs, per_run, best in rows:
        r = {k: n_runs / v[0] for k, v in best.items()}
        c = {k: 1e3 * v[1] / n_runs for k, v in best.items()}
        # CPU per run without the idle background over the loaded wall time (module docstring), then
        # with one 2-worker cluster's own background over the wall it would take on two idle cores
        own = {k: 1e3 * (v[1] - (bg_client + (0 if k == "serial" else k) * bg_worker) * v[0]) / n_runs
               for k, v in best.items()}
        own[2] *= 1.0 + (bg_client / 2 + 2 * bg_worker) / 2
        c["idle"] = min(2.0, 2 * own["serial"] / own[2])
        print(f"| {duration:g} s | {n_runs} | {per_run:.3f} | {r['serial']:.2f} | {r[1]:.2f} | {r[2]:.2f} | "
              f"{r[1] / r['serial']:.2f} | {r[2] / r['serial']:.2f} | {c['serial']:.0f}, {c[1]:.0f}, {c[2]:.0f} | "
              f"{c['idle']:.2f} | {100 * best[2][2] / 2:.0f} % | {best[2][3]} |")
    print()
    print(f"per-task overhead (1 worker, {n1} tasks of one 1 s run against one task of all {n1}): "
          f"{1e3 * np.median(cpus):.1f} ms of CPU per task = {100 * np.median(cpus) / serial_cpu_1s:.1f} % of a 1 s run's "
          f"{1e3 * serial_cpu_1s:.0f} ms; wall: {1e3 * np.median(walls):.1f} ms per task beyond its run = "
          f"{100 * np.median(walls) / rows[0][2]:.1f} % of a 1 s run ({rows[0][2]:.3f} s)")
    per_run, size, client_side = sorted(autos)[len(autos) // 2]
    print(f"with the automatic batch (the same {n1} runs, tasks of up to {size} runs): {1e3 * per_run:.2f} ms of CPU "
          f"per run beyond one task's = {100 * per_run / serial_cpu_1s:.1f} % of a 1 s run, of which this process "
          f"(client, scheduler, file) {1e3 * client_side:.2f} ms = {100 * client_side / serial_cpu_1s:.1f} %; "
          f"the cluster's fixed cost "
          f"of a sweep (one task on 1 worker against the serial loop, CPU): {1e3 * np.median(fixed):.0f} ms "
          f"(medians of {repeat} repeats)")
    print(f"idle background: {1e3 * bg_client:.0f} ms of CPU per s in this process (2 schedulers, 3 nannies), "
          f"{1e3 * bg_worker:.0f} ms per s in each worker")
    print(f"load average after: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")


if __name__ == "__main__":
    main()
