#!/usr/bin/env python3
"""Work-precision on the stiff plate: fe2flex's "stiff" and "DOP853" integrators
against Exudyn's generalized-alpha on the same mesh and the same modes (issue 8,
item 6).

    python benchmarks/bench_stiff.py                 # 1 s of the free plate, every method
    python benchmarks/bench_stiff.py --duration 0.5 --repeats 3

The plate is sample_meshes/calculix/plate_free (make_plate.py: 8 x 6 x 1 C3D20 of
aluminium, 8 elastic modes from 162 to 781 Hz). fe2flex reads ccx's modes from its
.frd; Exudyn's FEM interface (exudyn.FEM.FEMinterface) is given the same mesh
(the node positions), ccx's own mass and stiffness matrices of it (the deck
make_plate.plate_matrix_deck, *FREQUENCY, SOLVER=MATRIXSTORAGE, run here) and the
same 8 eigenvectors as its mode basis, and builds its ObjectFFRFreducedOrder
(floating frame of reference, the full non-linear rigid-flexible coupling) from
them. Both start from the same state: tumbling at omega = OMEGA0 rad/s (body
axes) with every mode moving (EPS0, EPSDOT0), no loads, no damping, so E is
constant. Both runs' E(t) at the output samples come from one function (fe2flex's
numpy reference energy, docs/theory.md §6.1, of the state each run reached:
Exudyn's frame velocity, rotation and modal coordinates mapped to fe2flex's
state), and the drift is max_t |E(t) - E(0)| / E(0).

Exudyn runs its defaults otherwise (modified Newton, relative tolerance 1e-8, the
dense solver for its 15 coordinates); rho_inf 0.9 is its default generalized-alpha,
1 the undamped one (energy-conserving on the linear modes).

Cost: wall time of the integration per simulated second (fe2flex: the compiled
loop, Trajectory.wall_time, and the whole simulate() call; Exudyn: SolveDynamic),
each the best of --repeats, measured side by side in one process. The table ends
with the ratio at equal drift: for each Exudyn point, the cost of the cheapest
fe2flex "stiff" run whose drift is at most Exudyn's, over Exudyn's cost.
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
SAMPLES = ROOT / "sample_meshes" / "calculix"

OMEGA0 = np.array([0.3, -0.2, 1.0])
#: mass-normalised modal amplitudes (kg^1/2 m) and rates: ~1e-6 m at the corners, the
#: elastic energy 1e-4 of the tumble's (the high modes a stiff model carries, barely excited)
EPS0 = 1e-6 * np.array([1.0, -2.0, 1.0, 0.5, 1.0, -1.0, 0.3, 1.0])
EPSDOT0 = 1e-4 * np.array([0.0, 1.0, 0.0, -1.0, 2.0, 0.0, 0.0, 1.0])
OUTPUT_STEP = 0.01
RTOLS_STIFF = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-10)
RTOLS_DOP853 = (1e-4, 1e-6, 1e-8)
EXUDYN_STEPS = (5e-3, 2e-3, 1e-3, 5e-4, 2e-4, 1e-4)
#: rho_inf of Exudyn's generalized-alpha: its default 0.9 (damps the high modes) and 1 (none)
SPECTRAL_RADII = (0.9, 1.0)

SCENARIO = """
[simulation]
duration = {duration}
output_step = {output_step}
rtol = {rtol}
[initial]
omega = {omega}
eps = {eps}
eps_dot = {eps_dot}
"""


def toml(v) -> str:
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def installed(name: str) -> bool:
    import importlib.util
    return importlib.util.find_spec(name) is not None


# -- the shared energy function ----------------------------------------------------
class Energy:
    """E = T + V of a state, by fe2flex's numpy reference (core.Dynamics.energy)."""

    def __init__(self, model):
        from fe2flex.simulation.run import make_dynamics
        from fe2flex.simulation.scenario import scenario_from_text
        sc = scenario_from_text(SCENARIO.format(duration=1.0, output_step=1.0, rtol=1e-9, omega=toml(OMEGA0),
                                                eps=toml(EPS0), eps_dot=toml(EPSDOT0))).fitted(model)
        self.dyn = make_dynamics(model, sc)

    def __call__(self, velocity, quaternion, omega, eps, eps_dot) -> np.ndarray:
        lay = self.dyn.layout
        out = np.empty(len(omega))
        for n in range(len(omega)):
            y = lay.pack(velocity=velocity[n], quaternion=quaternion[n], omega=omega[n], eps=eps[n],
                         eps_dot=eps_dot[n])
            out[n] = sum(self.dyn.energy(y))
        return out


def drift(E: np.ndarray) -> float:
    return float(np.max(np.abs(E - E[0])) / abs(E[0]))


# -- fe2flex -----------------------------------------------------------------------
def run_fe2flex(model, energy, integrator, rtol, duration, repeats):
    """One fe2flex run: loop and whole-call cost per simulated second, drift, steps."""
    from fe2flex.simulation.run import simulate
    from fe2flex.simulation.scenario import scenario_from_text
    sc = scenario_from_text(SCENARIO.format(duration=duration, output_step=OUTPUT_STEP, rtol=rtol,
                                            omega=toml(OMEGA0), eps=toml(EPS0), eps_dot=toml(EPSDOT0)))
    best_loop = best_call = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        traj = simulate(model, sc, integrator=integrator)
        best_call = min(best_call, time.perf_counter() - t0)
        best_loop = min(best_loop, traj.wall_time)
    E = energy(traj.velocity, traj.quaternion, traj.omega, traj.eps, traj.eps_dot)
    return dict(loop=best_loop / duration, call=best_call / duration, drift=drift(E), steps=traj.info["accepted_steps"],
                evaluations=traj.n_rhs)


# -- Exudyn --------------------------------------------------------------------------
def plate_matrices(workdir: Path):
    """ccx's mass and stiffness matrices of the free plate (symmetric, scipy CSR,
    rows node-major x, y, z over the nodes in id order) and the node ids."""
    import scipy.sparse as sp
    sys.path.insert(0, str(SAMPLES))
    from make_plate import plate_matrix_deck
    (workdir / "plate_matrices.inp").write_text(plate_matrix_deck(False))
    subprocess.run(["ccx", "plate_matrices"], cwd=workdir, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    dofs = [line.split(".") for line in (workdir / "plate_matrices.dof").read_text().split()]
    node = np.array([int(a) for a, _ in dofs])
    direction = np.array([int(b) for _, b in dofs]) - 1
    ids = np.unique(node)
    row = np.searchsorted(ids, node) * 3 + direction      # ccx's row -> node-major x, y, z

    def read(name):
        r, c, v = np.loadtxt(workdir / name, unpack=True)
        r, c = row[r.astype(int) - 1], row[c.astype(int) - 1]
        off = r != c
        A = sp.coo_matrix((np.concatenate([v, v[off]]), (np.concatenate([r, c[off]]), np.concatenate([c, r[off]]))),
                          shape=(3 * ids.size,) * 2)
        return A.tocsr()

    return read("plate_matrices.mas"), read("plate_matrices.sti"), ids


def exudyn_plate(workdir: Path):
    """(fem, modes): exudyn.FEM.FEMinterface of the plate with ccx's matrices and its
    8 elastic modes as the basis, and the FEModes fe2flex read."""
    from exudyn.FEM import FEMinterface
    from fe2flex.readers.calculix import read_calculix
    modes = read_calculix(SAMPLES / "plate_free.frd")
    elastic = np.flatnonzero(modes.frequency > 1.0)
    M, K, ids = plate_matrices(workdir)
    assert ids.size == modes.points.shape[0]
    fem = FEMinterface()
    fem.nodes = {"Position": np.ascontiguousarray(modes.points)}
    fem.massMatrix, fem.stiffnessMatrix = M, K
    Psi = modes.shapes[elastic].reshape(elastic.size, -1).T          # (3 n, 8), node-major
    fem.modeBasis = {"matrix": np.ascontiguousarray(Psi), "type": "NormalModes"}
    fem.eigenValues = (2 * np.pi * modes.frequency[elastic]) ** 2
    return fem, Psi, M, K


def run_exudyn(fem, energy, h, duration, repeats, spectral_radius):
    """One Exudyn run at step h s with rho_inf = spectral_radius: cost and drift."""
    import exudyn as exu
    from exudyn.FEM import ObjectFFRFreducedOrderInterface
    from exudyn.itemInterface import SensorNode
    best = math.inf
    for _ in range(repeats):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        cms = ObjectFFRFreducedOrderInterface(fem)
        obj = cms.AddObjectFFRFreducedOrder(mbs, positionRef=[0, 0, 0], initialVelocity=[0, 0, 0],
                                            initialAngularVelocity=list(OMEGA0), gravity=[0, 0, 0])
        nR, nG = obj["nRigidBody"], obj["nGenericODE2"]
        mbs.SetNodeParameter(nG, "initialCoordinates", list(EPS0))
        mbs.SetNodeParameter(nG, "initialCoordinates_t", list(EPSDOT0))
        kinds = {"v": (nR, exu.OutputVariableType.Velocity), "w": (nR, exu.OutputVariableType.AngularVelocityLocal),
                 "R": (nR, exu.OutputVariableType.RotationMatrix), "q": (nG, exu.OutputVariableType.Coordinates),
                 "qt": (nG, exu.OutputVariableType.Coordinates_t)}
        sensors = {k: mbs.AddSensor(SensorNode(nodeNumber=n, outputVariableType=o, storeInternal=True,
                                               writeToFile=False)) for k, (n, o) in kinds.items()}
        mbs.Assemble()
        s = exu.SimulationSettings()
        s.timeIntegration.endTime = duration
        s.timeIntegration.numberOfSteps = int(round(duration / h))
        s.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
        s.timeIntegration.verboseMode = 0
        s.solution.file.write = False
        s.solution.sensors.writePeriod = OUTPUT_STEP
        s.show.computationTime = False
        s.show.statistics = False
        t0 = time.perf_counter()
        mbs.SolveDynamic(s)
        best = min(best, time.perf_counter() - t0)
    data = {k: mbs.GetSensorStoredData(v)[:, 1:] for k, v in sensors.items()}
    from scipy.spatial.transform import Rotation
    Rm = data["R"].reshape(-1, 3, 3)
    quat = Rotation.from_matrix(Rm).as_quat()[:, [3, 0, 1, 2]]       # scalar first
    E = energy(data["v"], quat, data["w"], data["q"], data["qt"])
    return dict(loop=best / duration, drift=drift(E), steps=int(round(duration / h)))


# -- the table ------------------------------------------------------------------------
def cheapest_within(points, d):
    """The lowest cost of the points (drift, cost) whose drift is at most d (None: none)."""
    costs = [c for e, c in points if e <= d]
    return min(costs) if costs else None


def existing_samples(repeats):
    """The stiff integrator against DOP853 on a sample that is not stiff (the bus of
    bench_simulate.py with its four VSCMGs and open-loop slew): loop seconds,
    steps, the largest omega error against DOP853 at rtol 1e-12, atol 1e-15, the
    run's own energy drift, and what "auto" takes."""
    from fe2flex.cli.demo import bus_sample, demo_model
    from fe2flex.simulation.diagnostics import conservation_checks
    from fe2flex.simulation.run import simulate
    from fe2flex.simulation.scenario import load_scenario
    frd, slew = bus_sample()
    model, sc = demo_model(frd), load_scenario(slew)
    ref = simulate(model, replace(sc, rtol=1e-12, atol=1e-15))
    auto = simulate(model, sc, integrator="auto").info["messages"][0]
    print(f"\nthe bus sample ({model.n_modes} modes to {model.frequency[-1]:.3g} Hz, 4 VSCMGs, "
          f"{sc.duration:g} s slew): {auto}")
    print("| integrator | rtol | atol | steps | loop s | omega error rad/s | energy drift |")
    print("|---|---|---|---:|---:|---:|---:|")
    for rtol, atol in ((1e-9, 1e-12), (1e-6, 1e-12), (1e-9, 1e-9), (1e-6, 1e-9), (1e-9, 1e-6), (1e-6, 1e-6)):
        for integ in ("DOP853", "stiff"):
            best = math.inf
            for _ in range(repeats):
                traj = simulate(model, replace(sc, rtol=rtol, atol=atol), integrator=integ)
                best = min(best, traj.wall_time)
            err = float(np.max(np.abs(traj.omega - ref.omega)))
            e = {c.name: c.drift for c in conservation_checks(traj, model, 1.0, 1.0)}["energy"]
            print(f"| {integ} | {rtol:g} | {atol:g} | {traj.info['accepted_steps']} | {best:.3f} | {err:.2e} | "
                  f"{e:.2e} |")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--no-samples", action="store_true", help="the plate only, not the bus sample")
    args = ap.parse_args(argv)
    from fe2flex import extract
    model, _ = extract(SAMPLES / "plate_free.frd")
    energy = Energy(model)
    print(f"free plate, {model.n_modes} modes {model.frequency[0]:.0f}..{model.frequency[-1]:.0f} Hz, "
          f"{args.duration:g} s, output every {OUTPUT_STEP:g} s; load: {os.getloadavg()[0]:.1f}")
    rows = []
    for rtol in RTOLS_STIFF:
        rows.append(("fe2flex stiff", f"rtol {rtol:g}", run_fe2flex(model, energy, "stiff", rtol, args.duration,
                                                                      args.repeats)))
    for rtol in RTOLS_DOP853:
        rows.append(("fe2flex DOP853", f"rtol {rtol:g}", run_fe2flex(model, energy, "DOP853", rtol,
                                                                       args.duration, args.repeats)))
    if installed("exudyn"):
        with tempfile.TemporaryDirectory() as tmp:
            fem, *_ = exudyn_plate(Path(tmp))
        for rho in SPECTRAL_RADII:
            for h in EXUDYN_STEPS:
                rows.append((f"Exudyn gen-alpha rho {rho:g}", f"h {h:g} s",
                             run_exudyn(fem, energy, h, args.duration, args.repeats, rho)))
    else:
        print("exudyn is not installed (pip install exudyn): fe2flex alone")
    print(f"\n| method | setting | steps | energy drift | loop s per s | whole call s per s |")
    print("|---|---|---:|---:|---:|---:|")
    for name, setting, r in rows:
        call = f"{r['call']:.4f}" if "call" in r else ""
        print(f"| {name} | {setting} | {r['steps']} | {r['drift']:.2e} | {r['loop']:.4f} | {call} |")
    stiff = [(r["drift"], r["loop"]) for n, _, r in rows if n == "fe2flex stiff"]
    stiff_call = [(r["drift"], r["call"]) for n, _, r in rows if n == "fe2flex stiff"]
    exu_rows = [(n, s, r) for n, s, r in rows if n.startswith("Exudyn")]
    if exu_rows:
        print("\nat each Exudyn point: the cheapest fe2flex stiff run with at most its drift, cost over "
              "Exudyn's (< 1: fe2flex cheaper)")
        print("| Exudyn | setting | energy drift | loop ratio | whole-call ratio |")
        print("|---|---|---:|---:|---:|")
        for n, s, r in exu_rows:
            a, b = cheapest_within(stiff, r["drift"]), cheapest_within(stiff_call, r["drift"])
            fmt = lambda x: "none as accurate" if x is None else f"{x / r['loop']:.3f}"  # noqa: E731
            print(f"| {n} | {s} | {r['drift']:.2e} | {fmt(a)} | {fmt(b)} |")
    if not args.no_samples:
        existing_samples(args.repeats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
