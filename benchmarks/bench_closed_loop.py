"""Cost of closing the loop (issue 10: a 10 Hz controller costs at most 30 % more
wall time than the same run open loop).

Each case three ways, side by side, in turn within each repeat:
- open loop: the closed loop's held commands replayed as table profiles (a jump
  at every sample, so the integrator restarts at the same times and integrates
  the same motion);
- compiled: the built-in controller of the [controller] table (quaternion
  feedback, VSCMG steering, 10 Hz) inside the compiled loop (the default);
- Python driver: the same controller in numpy, called from Python once per
  sample around one compiled segment (control_loop="python": what a user's
  own Python callable gets), and the cheapest Python callable (Replay: the
  recorded commands returned one by one) for the driver's own cost.
Wall time is the integration loop's (traj.wall_time: compilation and the
per-sample diagnostics excluded; the controller included), the best of the
repeats. ms/sample: what the Python driver with the numpy controller costs
per sample over the compiled loop; driver: the same for Replay (the driver's
own share).

    python benchmarks/bench_closed_loop.py [--repeats 5] [--cases demo,bus,rigid]
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

# this checkout's fe2flex, not an installed copy (python puts benchmarks/ first on the path)
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fe2flex.cli.demo import demo_inputs, demo_model, pyramid_wheels  # noqa: E402
from fe2flex.control.controller import Command, Drive  # noqa: E402
from fe2flex.dynamics.inputs import input_starts  # noqa: E402
from fe2flex.extraction import extract  # noqa: E402
from fe2flex.model import FlexModel  # noqa: E402
from fe2flex.simulation.profiles import Table  # noqa: E402
from fe2flex.simulation.run import simulate  # noqa: E402
from fe2flex.simulation.scenario import InputSpec, load_scenario, scenario_from_text  # noqa: E402

SLEW = """
[simulation]
duration = {duration}
output_step = 0.1
rtol = 1e-10
atol = 1e-12
[initial]
wheel_speed = [300.0, 300.0, 300.0, 300.0]
[controller]
period = 0.1
bandwidth = 0.05
slew_rate = 0.02
slew_acceleration = 0.002
target = [0.9659258262890683, 0.0, 0.0, 0.25881904510252074]
steering = "vscmg"
"""


def replayed(model, scenario, traj):
    """The open-loop scenario whose profiles are the closed loop's held commands."""
    c = traj.control
    K, N = model.n_wheels, model.n_modes
    g0, s0, *_ = input_starts(K, N)
    ts = np.append(c.time, scenario.duration)
    times = np.repeat(ts, 2)[1:-1]                  # t0, t1, t1, t2, t2, ... (a jump at each sample)
    inputs = []
    for axis, start in (("gimbal", g0), ("spin", s0)):
        for j in range(K):
            values = np.repeat(c.command[:, start + j], 2)
            inputs.append(InputSpec(number=len(inputs) + 1, target="wheel", units="rad/s^2", wheel=j, axis=axis,
                                    kind="acceleration", profile=Table(tuple(times), tuple(values))))
    return replace(scenario, inputs=tuple(inputs), controller=None)


class Replay:
    """The cheapest Python controller there is: it returns, sample after sample,
    the commands a closed loop recorded (the same motion, so the same steps:
    what it adds to the open loop is the Python driver's own cost)."""

    def __init__(self, model, traj):
        K, N = model.n_wheels, model.n_modes
        g0, s0, *_ = input_starts(K, N)
        self.gimbal = traj.control.command[:, g0:g0 + K].copy()
        self.spin = traj.control.command[:, s0:s0 + K].copy()
        self.drive = Drive(("acceleration",) * K, ("acceleration",) * K, torque=False, force=False)
        self.k = 0

    def __call__(self, t, m):
        k, self.k = self.k, self.k + 1
        return Command(gimbal=self.gimbal[k], spin=self.spin[k])


def cases(names):
    out = {}
    if "demo" in names:
        frd, scenario = demo_inputs()
        out["demo spacecraft + 4 VSCMGs, 90 s slew"] = (demo_model(frd), load_scenario(scenario))
    if "bus" in names:
        bus, _ = extract(ROOT / "sample_meshes" / "calculix" / "bus_hub_clamped.frd", damping_ratio=0.005)
        out["CalculiX bus + 4 VSCMGs, 60 s slew"] = (bus.with_wheels(pyramid_wheels()),
                                                     scenario_from_text(SLEW.format(duration=60.0)))
    if "rigid" in names:
        rigid = FlexModel.rigid(400.0, np.diag([300.0, 250.0, 200.0])).with_wheels(pyramid_wheels())
        out["rigid + 4 VSCMGs, 60 s slew"] = (rigid, scenario_from_text(SLEW.format(duration=60.0)))
    return out


def timed(f):
    """(trajectory, CPU seconds of the whole call: set-up, integration and the
    diagnostics pass; the process's, so other processes' load does not count)."""
    c0 = time.process_time()
    traj = f()
    return traj, time.process_time() - c0


def main(repeats: int = 5, names=("demo", "bus", "rigid")):
    print("wall s: the integration loop's (traj.wall_time); CPU s: the whole simulate() call's; "
          f"best of {repeats}; ratios against open loop")
    print(f"{'run':<38} {'open s':>7} {'compiled s':>10} {'ratio':>6} {'Python s':>8} {'ratio':>6} "
          f"{'replay s':>8} {'ratio':>6} {'ms/sample':>9} {'driver':>6} {'evaluations':>11} {'max |dq|':>8}  "
          f"{'CPU open':>8} {'compiled':>8} {'ratio':>6} {'Python':>7} {'ratio':>6}")
    rows = []
    for name, (model, sc) in cases(names).items():
        closed = simulate(model, sc)                  # compiles, and gives the commands to replay
        open_sc = replayed(model, sc, closed)

        def replay():
            return simulate(model, sc, controller=Replay(model, closed))

        runs = {"open": lambda: simulate(model, open_sc), "compiled": lambda: simulate(model, sc),
                "python": lambda: simulate(model, sc, control_loop="python"), "replay": replay}
        for f in runs.values():
            f()                                       # compile every signature first
        best, cpu, last = {k: np.inf for k in runs}, {k: np.inf for k in runs}, {}
        for _ in range(repeats):
            for k, f in runs.items():
                last[k], spent = timed(f)
                best[k] = min(best[k], last[k].wall_time)
                cpu[k] = min(cpu[k], spent)
        o, c, p = last["open"], last["compiled"], last["python"]
        assert (c.info["control_loop"], p.info["control_loop"]) == ("compiled", "python")
        samples = c.control.time.size
        dq = float(np.max(np.abs(c.quaternion - p.quaternion)))
        r = last["replay"]
        # the same commands, the same steps; the numpy controller's commands differ from the
        # compiled one's by round-off, which may flip a few of the step controller's choices
        assert r.n_rhs == c.n_rhs == o.n_rhs, (o.n_rhs, c.n_rhs, r.n_rhs)
        row = dict(run=name, open=best["open"], compiled=best["compiled"], python=best["python"],
                   replay=best["replay"], ratio=best["compiled"] / best["open"],
                   python_ratio=best["python"] / best["open"], replay_ratio=best["replay"] / best["open"],
                   per_sample=(best["python"] - best["compiled"]) / samples * 1e3,
                   driver=(best["replay"] - best["compiled"]) / samples * 1e3, evaluations=c.n_rhs, python_evaluations=p.n_rhs, dq=dq,
                   cpu=cpu, cpu_ratio=cpu["compiled"] / cpu["open"], cpu_python_ratio=cpu["python"] / cpu["open"])
        rows.append(row)
        print(f"{name:<38} {row['open']:>7.3f} {row['compiled']:>10.3f} {row['ratio']:>6.2f} {row['python']:>8.3f} "
              f"{row['python_ratio']:>6.2f} {row['replay']:>8.3f} {row['replay_ratio']:>6.2f} {row['per_sample']:>9.2f} "
              f"{row['driver']:>6.2f} {c.n_rhs:>11d} {dq:>8.1e}  {cpu['open']:>8.3f} {cpu['compiled']:>8.3f} "
              f"{row['cpu_ratio']:>6.2f} {cpu['python']:>7.3f} {row['cpu_python_ratio']:>6.2f}", flush=True)
    return rows


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cases", default="demo,bus,rigid")
    a = ap.parse_args()
    main(a.repeats, a.cases.split(","))
