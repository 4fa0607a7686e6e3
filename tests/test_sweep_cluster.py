"""Sweeps on a real Dask LocalCluster of two worker processes (one per core of
CI's machine), shared by the tests of this module: results bit for bit those of
a serial loop over the same samples, every run exactly once when a worker is
killed mid-sweep, a resumed sweep running exactly the simulations that were
missing (counted on the workers), closed-loop sweeps of gains and noise seeds.

The cluster starts once (its workers load numba's kernels once each); the tests
here take 40-80 s together on this 2-core machine under a load of 4-8 (each
run is ~10 ms: most of it is the cluster's start, numba's kernels loading in each
new worker process, and the CLI subprocesses' start), the price of a real
cluster, a real killed worker's restart and a real Ctrl-C."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from distributed import Client

from fe2flex.errors import Interrupted
from fe2flex.h5.sweep import DONE, read_results
from fe2flex.sweep.execute import local_cluster, run_sweep
from fe2flex.simulation.report import run_report
from fe2flex.simulation.run import simulate
from fe2flex.simulation.scenario import scenario_from_text
from fe2flex.sweep.runner import Payload, report_scalar, run_one
from fe2flex.sweep.spec import load_plan
from sweep_fixtures import CLOSED_LOOP, DISPERSIONS, OPEN_LOOP, ROOT, write_spec

HISTORIES = '[output]\nhistories = ["omega", "eps"]\nhistory_step = 0.04\n'


@pytest.fixture(scope="module")
def client():
    cluster = local_cluster(2)        # the one `fe2flex sweep` starts, with 2 workers
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


#: 3 s runs (~20 ms each here): a 200-run sweep lasts long enough (~2 s on two workers) to be
#: interrupted mid-way from outside (the CLI subprocess); with 1 s runs, once the kernels got
#: 1.5x faster, the last 170 runs could end between the poll that saw 30 and the signal
LONGER = OPEN_LOOP.replace("duration = 0.2\n", "duration = 3.0\n")


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    assert LONGER != OPEN_LOOP
    return load_plan(write_spec(tmp_path_factory.mktemp("sweep"), DISPERSIONS, scenario=LONGER, extra=HISTORIES))


@pytest.fixture(scope="module")
def serial(plan):
    """The serial loop: run_one over every sample, in this process."""
    payload = Payload.of(plan)
    return [run_one(payload, k, plan.values[k]) for k in range(plan.runs)]


def _counting_simulations():
    """On a worker: fe2flex.simulation.run.simulate wrapped so that each call is
    counted (run_one looks it up at each run), the count set to 0."""
    import fe2flex.simulation.run as run
    real = getattr(run, "uncounted_simulate", run.simulate)
    run.uncounted_simulate, run.simulations = real, 0

    def counted(*args, **kw):
        run.simulations += 1
        return real(*args, **kw)
    run.simulate = counted


def _simulations() -> int:
    import fe2flex.simulation.run as run
    return getattr(run, "simulations", 0)


def _busy(dask_worker) -> int:
    return len(dask_worker.state.executing) + len(dask_worker.state.ready)


def count_simulations(client):
    """Start counting the simulations every worker runs, once the tasks of an
    interrupted sweep still running there (a cancelled task runs to its end) are
    done; returns the function that gives the count so far."""
    deadline = time.monotonic() + 120
    while sum(client.run(_busy).values()) and time.monotonic() < deadline:
        time.sleep(0.1)
    client.run(_counting_simulations)
    return lambda: sum(client.run(_simulations).values())


def assert_same_as_serial(path, plan, serial):
    r = read_results(path)
    assert np.all(r.status == DONE)
    for j, m in enumerate(plan.metrics):
        want = np.array([s.metrics[j] for s in serial])
        assert np.array_equal(r.metrics[m.name], want, equal_nan=True), m.name
    for name, _, _ in plan.histories:
        assert np.array_equal(r.histories[name], np.array([s.histories[name] for s in serial])), name
    assert np.array_equal(r.n_rhs, [s.n_rhs for s in serial])
    for p, col in zip(plan.parameters, plan.values.T):
        assert np.array_equal(r.parameters[p.name], col)
    return r


def test_a_200_run_sweep_equals_the_serial_loop_run_by_run(client, plan, serial, tmp_path):
    assert plan.runs == 200 and len(plan.parameters) == 1 + 3 + 4 + 1 + 9 + 1
    out = tmp_path / "r.h5"
    outcome = run_sweep(plan, out, client=client)
    assert (outcome.computed, outcome.already, outcome.duplicates) == (200, 0, 0)
    r = assert_same_as_serial(out, plan, serial)
    assert np.all(r.session == 1)
    # the sweep did disperse: every run differs from the others
    assert len(np.unique(r.metrics["manoeuvre.rotation_angle"])) == 200


def test_killing_a_worker_mid_sweep_still_yields_every_run_exactly_once(client, plan, serial, tmp_path):
    killed = {}

    def kill_a_busy_worker(outcome):
        if killed or outcome.computed < 20:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if not busy:        # every task in flight finished already: try again after the next one
            return
        pids = client.run(os.getpid)
        killed["address"], killed["pid"] = busy[0], pids[busy[0]]
        os.kill(killed["pid"], signal.SIGKILL)

    out = tmp_path / "r.h5"
    outcome = run_sweep(plan, out, client=client, batch=2, on_batch=kill_a_busy_worker)
    assert killed, "no worker was killed: the sweep ended first"
    assert (outcome.computed, outcome.duplicates) == (200, 0)
    r = assert_same_as_serial(out, plan, serial)
    assert np.all(r.session == 1)
    client.wait_for_workers(2, timeout=120)
    assert killed["pid"] not in client.run(os.getpid).values()     # its nanny started a new one


def test_an_interrupted_sweep_resumes_computing_only_the_missing_runs(client, plan, serial, tmp_path):
    out = tmp_path / "r.h5"

    def ctrl_c(outcome):
        if outcome.computed >= 60:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted, match=r"interrupted: \d+ of 200 runs done .* the same command computes the rest"):
        run_sweep(plan, out, client=client, batch=4, on_batch=ctrl_c)
    first = read_results(out)
    done = int(np.sum(first.status == DONE))
    assert 60 <= done < 200
    simulations = count_simulations(client)
    outcome = run_sweep(plan, out, client=client, batch=4)
    assert simulations() == 200 - done
    assert (outcome.already, outcome.computed, outcome.session) == (done, 200 - done, 2)
    r = assert_same_as_serial(out, plan, serial)
    assert np.sum(r.session == 1) == done and np.sum(r.session == 2) == 200 - done
    again = run_sweep(plan, out, client=client)
    assert (again.computed, again.already) == (0, 200) and simulations() == 200 - done


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "killed"])
def test_an_interrupted_or_killed_client_leaves_a_file_the_same_command_completes(signum, client, plan, serial,
                                                                                   tmp_path):
    out = tmp_path / "r.h5"
    cmd = [sys.executable, "-m", "fe2flex.cli.main", "sweep", plan.spec.source, "-o", str(out), "-q",
           "--scheduler", client.scheduler.address, "--batch", "2"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    done, deadline = 0, time.monotonic() + 180
    while done < 30 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
        if out.exists():
            try:
                with h5py.File(out, "r", locking=False) as f:
                    done = int(np.sum(f["runs/status"][()] == DONE))
            except OSError:
                pass
    assert proc.poll() is None, f"the sweep ended before it could be stopped: {proc.communicate()}"
    os.kill(proc.pid, signum)
    stdout, stderr = proc.communicate(timeout=120)
    first = read_results(out)
    done = int(np.sum(first.status == DONE))
    assert 30 <= done < 200
    if signum == signal.SIGINT:
        assert proc.returncode == 130, stderr
        assert stderr.strip().splitlines()[-1] == (f"fe2flex: interrupted: {done} of 200 runs done (in {out}); "
                                                    "the same command computes the rest")
    simulations = count_simulations(client)
    outcome = run_sweep(plan, out, client=client)
    assert simulations() == 200 - done
    assert (outcome.already, outcome.computed) == (done, 200 - done)
    assert_same_as_serial(out, plan, serial)


def test_a_closed_loop_sweep_of_gains_and_noise_seeds_equals_the_serial_loop(client, tmp_path):
    body = ('[[dispersion]]\nparameter = "controller.bandwidth"\ndistribution = "uniform"\nlow = 0.03\nhigh = 0.1\n'
            '[[dispersion]]\nparameter = "controller.seed"\ndistribution = "integers"\nlow = 0\nhigh = 1000\n'
            '[[dispersion]]\nparameter = "structure.mass"\ndistribution = "uniform"\nlow = 0.9\nhigh = 1.1\n')
    plan = load_plan(write_spec(tmp_path, body, scenario=CLOSED_LOOP, runs=12, sampling="latin-hypercube"))
    assert plan.closed_loop and plan.metrics[0].name == "control.final_pointing_error"
    payload = Payload.of(plan)
    serial = [run_one(payload, k, plan.values[k]) for k in range(plan.runs)]
    run_sweep(plan, tmp_path / "r.h5", client=client, batch=3)
    r = assert_same_as_serial(tmp_path / "r.h5", plan, serial)
    assert np.all(r.parameters["controller.seed"] == np.round(r.parameters["controller.seed"]))
    # the gains and the seed both act on the outcome
    assert len(np.unique(r.metrics["control.final_pointing_error"])) == 12


def test_a_closed_loop_sweep_of_pd_gains_equals_scenarios_with_those_gains_written_in(client, tmp_path):
    # PD gains near the 0.05 Hz bandwidth's on Di Gennaro's platform (J_c = diag(350, 270, 190) kg m^2:
    # K = 2 w^2 J, C = 2 zeta w J, control/attitude.py pd_gains), each axis dispersed by a factor 0.5-1.5
    kp, kd = np.array([70.0, 54.0, 38.0]), np.array([154.0, 119.0, 84.0])
    gains = CLOSED_LOOP + f"kp = {kp.tolist()}\nkd = {kd.tolist()}\n"
    body = "".join(f'[[dispersion]]\nparameter = "controller.{k}[{a}]"\ndistribution = "uniform"\n'
                   f"low = {0.5 * float(g[a])!r}\nhigh = {1.5 * float(g[a])!r}\n"
                   for k, g in (("kp", kp), ("kd", kd)) for a in range(3))
    plan = load_plan(write_spec(tmp_path, body, scenario=gains, runs=8, sampling="latin-hypercube"))
    assert [p.name for p in plan.parameters] == [f"controller.{k}[{a}]" for k in ("kp", "kd") for a in range(3)]
    run_sweep(plan, tmp_path / "r.h5", client=client, batch=2)
    r = read_results(tmp_path / "r.h5")
    assert np.all(r.status == DONE)
    # the independent route: each sample's gains written into the scenario's text, simulated as `simulate` does
    model = plan.model
    for k in range(plan.runs):
        v = plan.values[k]
        text = CLOSED_LOOP + f"kp = {v[:3].tolist()}\nkd = {v[3:].tolist()}\n"
        sc = scenario_from_text(text)
        report = run_report(model, sc, simulate(model, sc))
        for m in plan.metrics:
            assert r.metrics[m.name][k] == report_scalar(report, m.name) or (
                np.isnan(r.metrics[m.name][k]) and np.isnan(report_scalar(report, m.name))), (k, m.name)
    # the gains act: no two runs settle to the same pointing error
    assert len(np.unique(r.metrics["control.final_pointing_error"])) == plan.runs
