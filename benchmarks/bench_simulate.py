"""Whole simulation runs: what the integrator loop costs on top of the right-hand side.

    python benchmarks/bench_simulate.py [--quick]

Runs (issue 4, "Speed"), each at rtol 1e-10, atol 1e-12, DOP853:
- the Di Gennaro spacecraft (MODEL.md section 7, sample_meshes/di_gennaro.toml's
  invariants) with the four-VSCMG pyramid instead of its reaction wheels, 100 s,
  wheels at 300 rad/s, gimbals 0 and 2 driven by a sine acceleration;
- the bundled CalculiX spacecraft of `fe2flex demo` (12 appendage modes, four
  VSCMGs), its 30 s slew.

For each: wall time of the integration, RHS evaluations, evaluations per second of
the whole run, and the same for the RHS alone (timed on the states of the run
with the same inputs), and the loop's overhead = (run time / n_rhs) / (RHS time) - 1.
The goal is an overhead below 50 %.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fe2flex.cli.demo import demo_inputs, demo_model, pyramid_wheels  # noqa: E402
from fe2flex.simulation.run import make_dynamics, simulate  # noqa: E402
from fe2flex.simulation.scenario import load_scenario, scenario_from_text  # noqa: E402
from fe2flex.spec import model_from_spec  # noqa: E402

DG_SCENARIO = """
[simulation]
duration = {duration}
output_step = 0.1
rtol = 1e-10
atol = 1e-12
[initial]
omega = [0.01, -0.005, 0.02]
wheel_speed = [300.0, 300.0, 300.0, 300.0]
[[input]]
wheel = 0
axis = "gimbal"
kind = "acceleration"
profile = "sine"
amplitude = 0.01
frequency = 0.05
[[input]]
wheel = 2
axis = "gimbal"
kind = "acceleration"
profile = "sine"
amplitude = -0.01
frequency = 0.05
"""


def di_gennaro_with_pyramid():
    """Di Gennaro's invariants (sample_meshes/di_gennaro.toml) with its three
    reaction wheels replaced by the VSCMG pyramid of `fe2flex demo` (their point
    masses stay in J, as the spec says; the pyramid's are added)."""
    from dataclasses import replace
    m = model_from_spec((ROOT / "sample_meshes" / "di_gennaro.toml").read_text(), "di_gennaro")
    return replace(m, wheels=type(m.wheels).empty()).with_wheels(pyramid_wheels())


def rhs_alone(model, scenario, traj, repeats=3):
    """Seconds per RHS call on the run's own states (best of ``repeats``)."""
    sc = scenario.fitted(model)
    dyn = make_dynamics(model, sc)
    lay = dyn.layout
    Y = [lay.pack(position=traj.position[i], velocity=traj.velocity[i], quaternion=traj.quaternion[i],
                  omega=traj.omega[i], eps=traj.eps[i], eps_dot=traj.eps_dot[i],
                  gimbal_angle=traj.gimbal_angle[i], gimbal_rate=traj.gimbal_rate[i],
                  wheel_speed=traj.wheel_speed[i], work=[traj.work[i]]) for i in range(traj.n_samples)]
    dyn.rhs(0.0, Y[0])  # compile / warm up
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for t, y in zip(traj.time, Y):
            dyn.rhs(t, y)
        best = min(best, (time.perf_counter() - t0) / len(Y))
    return best, dyn.backend


def bench(name, model, scenario):
    from dataclasses import replace
    simulate(model, replace(scenario, duration=1.0, output_step=0.5))  # warm up (numba compiles)
    traj = simulate(model, scenario)
    t_rhs, backend = rhs_alone(model, scenario, traj)
    per_eval = traj.wall_time / traj.n_rhs
    return {"name": name, "N": model.n_modes, "K": model.n_wheels, "duration": scenario.duration,
            "backend": backend, "wall": traj.wall_time, "n_rhs": traj.n_rhs,
            "run_per_s": traj.n_rhs / traj.wall_time, "rhs_per_s": 1.0 / t_rhs,
            "overhead": per_eval / t_rhs - 1.0}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10 s instead of 100 s for Di Gennaro")
    args = ap.parse_args(argv)
    rows = [bench("Di Gennaro + 4 VSCMGs", di_gennaro_with_pyramid(),
                  scenario_from_text(DG_SCENARIO.format(duration=10.0 if args.quick else 100.0)))]
    frd, slew = demo_inputs()
    rows.append(bench("CalculiX bus (demo) + 4 VSCMGs", demo_model(frd), load_scenario(slew)))
    print(f"{'run':<32} {'N':>3} {'K':>2} {'T s':>6} {'backend':>7} {'wall s':>8} {'n_rhs':>8} "
          f"{'run eval/s':>11} {'RHS eval/s':>11} {'loop adds':>10}")
    for r in rows:
        print(f"{r['name']:<32} {r['N']:>3} {r['K']:>2} {r['duration']:>6.0f} {r['backend']:>7} {r['wall']:>8.3f} "
              f"{r['n_rhs']:>8d} {r['run_per_s']:>11.3g} {r['rhs_per_s']:>11.3g} {100 * r['overhead']:>9.0f}%")
    return rows


if __name__ == "__main__":
    main()
