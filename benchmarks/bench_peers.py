"""fe2flex against the peer simulators that are installed (`pip install '.[peers]'`).

    python benchmarks/bench_peers.py [--quick]

Basilisk (bsk): a rigid 500 kg hub (J = diag(420, 380, 300) kg m^2) with the
four-VSCMG pyramid of `fe2flex demo` (gimbal rates 0.001, -0.001, 0.002, 0 rad/s,
body rate [0.001, -0.002, 0.003] rad/s), 60 s, output every 0.01 s: free, and
torque-driven (constant gimbal and wheel motor torques), with two wheel speeds:
- fast wheels, 300 rad/s (30 N m s each): the free gimbals swing at about 2 Hz
  through +-0.36 rad/s, and the run is sensitive to its initial state (an error
  of 1e-10 relative at one step grows to 1e-5 relative after 60 s): at the loose
  end every integrator's error is the size of the motion itself;
- slow wheels, 30 rad/s (3 N m s each): the same hub and pyramid with a tenth of
  the momentum; the gimbal mode is ten times slower and the run is not sensitive:
  errors fall with the step as the methods' orders say.
Basilisk's VSCMGStateEffector (balanced model) gets the same assemblies: wheel
spin inertia Iws, wheel transverse inertia 0.01 kg m^2 and the gimbal frame the
rest of Ys, Yt, Yg, the mass split between wheel and gimbal at the same point.

A work-precision table: wall time against the largest error in omega (rad/s)
and in attitude (rad, the angle of q^-1 q_ref) over the samples, against
fe2flex at rtol 1e-13 (Basilisk's RK4 converges to it at 4th order: the two
simulators integrate the same equations); "rel" is the omega error over the
largest |omega| of the run. fe2flex at rtol 1e-5..1e-12: the loop
(Trajectory.wall_time) and the whole simulate() call, post-processing = call -
loop, given as a share of the loop and per output sample; Basilisk's RK4 at dt
1e-2..1e-3 and RKF78: ExecuteSimulation and the whole set-up + run. "x at equal
accuracy": Basilisk's ExecuteSimulation over the cheapest fe2flex whole call
whose omega and attitude errors are both no larger.
Then whole processes: `fe2flex simulate` of the fast-wheel free case against a
script that builds and runs the same Basilisk case (RK4 1e-2), and `fe2flex --help`.

Times are the best of --repeats, each configuration timed in turn within one
run, on a shared machine: the ratios are what to read.
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fe2flex.cli.demo import pyramid_wheels  # noqa: E402
from fe2flex.model import FlexModel  # noqa: E402
from fe2flex.simulation.run import simulate  # noqa: E402
from fe2flex.simulation.scenario import scenario_from_text  # noqa: E402
from fe2flex.simulation.studies import attitude_error  # noqa: E402

MHUB = 500.0
JHUB = np.diag([420.0, 380.0, 300.0])
OMEGA0 = [0.001, -0.002, 0.003]
#: wheel speeds of the two cases, rad/s (module docstring)
FAST_WHEELS, SLOW_WHEELS = 300.0, 30.0
GIMBAL_RATE = [0.001, -0.001, 0.002, 0.0]
IW_TRANSVERSE = 0.01
#: gimbal and wheel motor torques, N m: small, because free gimbals on wheels
#: holding 30 N m s each make a run sensitive to its initial state (with 100x
#: these gimbal torques, or rates ten times the ones above, two runs at rtol 1e-11
#: and 1e-13 differ by 5e-2 rad/s after 60 s: no integrator is then "accurate")
TORQUES = (np.array([2e-4, -1e-4, 1.5e-4, 5e-5]), np.array([0.003, -0.002, 0.001, 0.004]))


def installed(name: str) -> bool:
    return importlib.util.find_spec(name) is not None


def fe2flex_model():
    return FlexModel.rigid(MHUB, JHUB, source="bench_peers hub").with_wheels(pyramid_wheels())


def scenario_text(duration, rtol, torques=None, wheel_speed=FAST_WHEELS):
    txt = (f"[simulation]\nduration = {duration}\noutput_step = 0.01\nrtol = {rtol}\natol = {rtol * 1e-2}\n"
           f"[initial]\nomega = {OMEGA0}\nwheel_speed = {[wheel_speed] * 4}\ngimbal_rate = {GIMBAL_RATE}\n")
    if torques is not None:
        for j in range(4):
            for axis, v in (("gimbal", torques[0][j]), ("spin", torques[1][j])):
                txt += f'[[input]]\nwheel = {j}\naxis = "{axis}"\nkind = "torque"\nvalue = {v}\n'
    return txt


def run_fe2flex(model, duration, rtol, torques, wheel_speed=FAST_WHEELS):
    sc = scenario_text(duration, rtol, torques, wheel_speed)
    t0 = time.perf_counter()
    traj = simulate(model, scenario_from_text(sc))
    return traj, time.perf_counter() - t0


def run_basilisk(duration, dt, torques, integrator="rk4", tol=1e-10, wheel_speed=FAST_WHEELS):
    """(times, sigma_BN (nt,3), omega (nt,3), ExecuteSimulation s, whole s)."""
    from Basilisk.architecture import messaging
    from Basilisk.simulation import spacecraft, svIntegrators, vscmgStateEffector
    from Basilisk.utilities import SimulationBaseClass, macros
    start = time.perf_counter()
    W = pyramid_wheels()
    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("p")
    proc.addTask(sim.CreateNewTask("t", macros.sec2nano(dt)))
    sc = spacecraft.Spacecraft()
    sc.hub.mHub = MHUB
    sc.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    sc.hub.IHubPntBc_B = JHUB.tolist()
    sc.hub.omega_BN_BInit = [[w] for w in OMEGA0]
    eff = vscmgStateEffector.VSCMGStateEffector()
    t0 = np.cross(W.gimbal_axis, W.spin_axis)       # gt = gg x gs, as fe2flex's t = g x s
    for j in range(4):
        c = messaging.VSCMGConfigMsgPayload()
        c.rGB_B = [[x] for x in W.position[j]]
        c.gsHat0_B = [[x] for x in W.spin_axis[j]]
        c.gtHat0_B = [[x] for x in t0[j]]
        c.ggHat_B = [[x] for x in W.gimbal_axis[j]]
        c.rGcG_G = [[0.0], [0.0], [0.0]]
        c.u_s_max = c.u_s_min = c.u_g_max = c.u_g_min = -1
        c.u_s_f = c.u_g_f = c.u_g_current = 0.0
        c.wheelLinearFrictionRatio = c.gimbalLinearFrictionRatio = -1
        c.Omega, c.gamma, c.gammaDot = wheel_speed, 0.0, GIMBAL_RATE[j]
        c.Omega_max, c.gammaDot_max = 1e6, -1
        c.IW1, c.IW2, c.IW3 = W.Iws[j], IW_TRANSVERSE, IW_TRANSVERSE
        c.IG1, c.IG2, c.IG3 = W.Ys[j] - W.Iws[j], W.Yt[j] - IW_TRANSVERSE, W.Yg[j] - IW_TRANSVERSE
        c.U_s = c.U_d = c.l = c.L = 0.0
        c.massW = c.massG = W.mass[j] / 2
        c.VSCMGModel = 0                                # balanced wheels
        eff.AddVSCMG(c)
    sc.addStateEffector(eff)
    cmd = messaging.VSCMGArrayTorqueMsgPayload()
    g, s = (np.zeros(4), np.zeros(4)) if torques is None else torques
    cmd.gimbalTorque = list(map(float, g)) + [0.0] * (len(cmd.gimbalTorque) - 4)
    cmd.wheelTorque = list(map(float, s)) + [0.0] * (len(cmd.wheelTorque) - 4)
    msg = messaging.VSCMGArrayTorqueMsg().write(cmd)
    eff.cmdsInMsg.subscribeTo(msg)
    if integrator == "rkf78":
        integ = svIntegrators.svIntegratorRKF78(sc)
        integ.relTol, integ.absTol = tol, tol * 1e-2
        sc.setIntegrator(integ)
    sim.AddModelToTask("t", eff)
    sim.AddModelToTask("t", sc)
    rec = sc.scStateOutMsg.recorder(macros.sec2nano(0.01))
    sim.AddModelToTask("t", rec)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(duration))
    t1 = time.perf_counter()
    sim.ExecuteSimulation()
    t2 = time.perf_counter()
    return rec.times() * 1e-9, np.array(rec.sigma_BN), np.array(rec.omega_BN_B), t2 - t1, t2 - start


def mrp_to_quaternion(sigma):
    """Basilisk's sigma_BN -> the scalar-first quaternion of [BN]; [NB] = A(q), so
    this is fe2flex's body-to-inertial q (same four numbers)."""
    s2 = np.sum(sigma * sigma, axis=1, keepdims=True)
    return np.hstack([1 - s2, 2 * sigma]) / (1 + s2)


def errors(omega, q, ref):
    n = min(len(omega), ref.n_samples)
    return (float(np.max(np.abs(omega[:n] - ref.omega[:n]))),
            float(np.max(attitude_error(q[:n], ref.quaternion[:n]))))


def basilisk_case(duration, torques, repeats, ref, wheel_speed):
    rows = []
    for label, dt, integ, tol in (("RK4 dt 1e-2", 1e-2, "rk4", 0), ("RK4 dt 5e-3", 5e-3, "rk4", 0),
                                  ("RK4 dt 2e-3", 2e-3, "rk4", 0), ("RK4 dt 1e-3", 1e-3, "rk4", 0),
                                  ("RKF78 tol 1e-8", 1e-2, "rkf78", 1e-8), ("RKF78 tol 1e-11", 1e-2, "rkf78", 1e-11)):
        best = None
        for _ in range(repeats):
            t, sig, om, ex, whole = run_basilisk(duration, dt, torques, integ, tol, wheel_speed)
            best = (ex, whole) if best is None or ex < best[0] else best
        ew, eq = errors(om, mrp_to_quaternion(sig), ref)
        rows.append({"peer": "Basilisk", "config": label, "loop": best[0], "whole": best[1], "ew": ew, "eq": eq})
    return rows


#: fe2flex's tolerances in the table (rtol; atol = rtol / 100), half a decade apart so that
#: "the cheapest run at least as accurate" is not far from the peer's accuracy
RTOLS = (1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11, 3e-12, 1e-12)


def fe2flex_case(model, duration, torques, repeats, ref, wheel_speed):
    rows = []
    for rtol in RTOLS:
        best = None
        for _ in range(repeats):
            traj, whole = run_fe2flex(model, duration, rtol, torques, wheel_speed)
            best = (traj, whole) if best is None or whole < best[1] else best
        traj, whole = best
        ew, eq = errors(traj.omega, traj.quaternion, ref)
        rows.append({"peer": "fe2flex", "config": f"rtol {rtol:.0e}", "loop": traj.wall_time, "whole": whole,
                     "ew": ew, "eq": eq, "post": whole - traj.wall_time, "n_rhs": traj.n_rhs,
                     "samples": traj.n_samples})
    return rows


def diagnostics_floor(model, duration, torques, wheel_speed, ref, repeats):
    """Seconds of the compiled energy, momenta and torques alone at the reference
    run's samples (what any whole call must add to its loop; best of repeats)."""
    from fe2flex.simulation.compiled import trajectory_diagnostics
    from fe2flex.simulation.run import encode_inputs, make_dynamics
    sc = scenario_from_text(scenario_text(duration, 1e-8, torques, wheel_speed)).fitted(model)
    dyn, enc = make_dynamics(model, sc), encode_inputs(sc, model)
    Y = np.column_stack([getattr(ref, f).reshape(ref.n_samples, -1) for f in ref.STATE_FIELDS] + [ref.work])
    best = np.inf
    for _ in range(max(repeats, 5)):
        t0 = time.perf_counter()
        trajectory_diagnostics(dyn, enc, ref.time, Y)
        best = min(best, time.perf_counter() - t0)
    return best


def print_case(name, fe, peers, scale):
    print(f"\n{name}: wall s (best of the repeats); errors against fe2flex rtol 1e-13; "
          f"largest |omega| {scale:.3g} rad/s")
    print(f"{'simulator':<9} {'configuration':<16} {'loop s':>8} {'whole s':>8} {'post %':>7} {'us/smp':>7} "
          f"{'omega err':>10} {'rel':>8} {'att err':>10} {'x at equal accuracy':>20}")
    for r in fe:
        post = f"{100 * r['post'] / r['loop']:6.0f}%"
        per = f"{1e6 * r['post'] / r['samples']:7.2f}"
        print(f"{r['peer']:<9} {r['config']:<16} {r['loop']:8.4f} {r['whole']:8.4f} {post:>7} {per:>7} "
              f"{r['ew']:10.2e} {r['ew'] / scale:8.1e} {r['eq']:10.2e}")
    for r in peers:
        ok = [f for f in fe if f["ew"] <= r["ew"] and f["eq"] <= r["eq"]]
        ratio = ""
        if ok:
            f = min(ok, key=lambda f: f["whole"])
            ratio = f"{r['loop'] / f['whole']:.1f}x ({f['config']})"
        print(f"{r['peer']:<9} {r['config']:<16} {r['loop']:8.4f} {r['whole']:8.4f} {'':>7} {'':>7} "
              f"{r['ew']:10.2e} {r['ew'] / scale:8.1e} {r['eq']:10.2e} {ratio:>20}")


BASILISK_SCRIPT = """
import sys
sys.path.insert(0, {root!r})
sys.path.insert(0, {bench!r})
from bench_peers import run_basilisk
run_basilisk({duration}, 1e-2, None)
"""


def processes(duration, repeats):
    """Whole processes: fe2flex simulate of the free case, the Basilisk script, --help."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = {}
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        fe2flex_model().save(d / "hub.h5")
        (d / "free.toml").write_text(scenario_text(duration, 1e-10))
        (d / "bsk.py").write_text(BASILISK_SCRIPT.format(root=str(ROOT), bench=str(ROOT / "benchmarks"),
                                                         duration=duration))
        cmds = {"fe2flex simulate (free case, rtol 1e-10)":
                [sys.executable, "-m", "fe2flex.cli.main", "simulate", str(d / "hub.h5"), "-s",
                 str(d / "free.toml"), "-q"],
                "fe2flex --help": [sys.executable, "-m", "fe2flex.cli.main", "--help"]}
        if installed("Basilisk"):
            cmds["Basilisk script (free case, RK4 dt 1e-2)"] = [sys.executable, str(d / "bsk.py")]
        for name, cmd in cmds.items():
            best = np.inf
            for _ in range(repeats):
                t0 = time.perf_counter()
                subprocess.run(cmd, env=env, cwd=d, check=True, stdout=subprocess.DEVNULL)
                best = min(best, time.perf_counter() - t0)
            out[name] = best
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10 s runs instead of 60 s")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    duration = 10.0 if args.quick else 60.0
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    model = fe2flex_model()
    run_fe2flex(model, 1.0, 1e-8, TORQUES)                  # load the compiled kernels
    for wheels, wheel_speed in (("fast wheels", FAST_WHEELS), ("slow wheels", SLOW_WHEELS)):
        for name, torques in (("free", None), ("torque-driven", TORQUES)):
            ref, _ = run_fe2flex(model, duration, 1e-13, torques, wheel_speed)
            fe = fe2flex_case(model, duration, torques, args.repeats, ref, wheel_speed)
            peers = basilisk_case(duration, torques, args.repeats, ref, wheel_speed) if installed("Basilisk") else []
            print_case(f"rigid hub + 4 VSCMGs, {wheels} ({wheel_speed:g} rad/s), {duration:g} s, {name}", fe, peers,
                       float(np.max(np.abs(ref.omega))))
            floor = diagnostics_floor(model, duration, torques, wheel_speed, ref, args.repeats)
            print(f"post-processing floor: the compiled diagnostics alone at the {ref.n_samples} samples "
                  f"{1e3 * floor:.2f} ms ({1e6 * floor / ref.n_samples:.2f} us a sample)")
    if not installed("Basilisk"):
        print("\nBasilisk: not installed (pip install bsk)")
    print("\nwhole processes (best of the repeats):")
    for name, t in processes(duration, args.repeats).items():
        print(f"  {name:<45} {t:7.2f} s")
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
