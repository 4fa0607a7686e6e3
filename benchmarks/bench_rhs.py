"""Cost of one right-hand side against the number of modes N (issue 4, "Speed").

Four VSCMGs in a pyramid (skew angle 54.74 deg), both axes torque-driven; a
synthetic normal-mode model (diagonal modal mass, stiffness and damping; dense
random L, S, G, P, H with the symmetries of docs/theory.md §2.1). For each N, the
explicit form (docs/theory.md §4) and the coupled form (§5: dense LU of
the 6+N+2K mass matrix, LAPACK), each in numpy (the reference) and compiled with
numba. Times are the best of several repeats (the least disturbed by other load
on the machine), in us per call.

    python benchmarks/bench_rhs.py [N ...]
    python benchmarks/bench_rhs.py --baseline DIR [N ...]

``--baseline DIR`` compares this checkout's compiled explicit kernel with DIR's
(another checkout, e.g. ``git archive main | tar -x -C DIR``): the CPU time of
one evaluation called from compiled code (what the compiled integrator pays;
a call from Python adds the dispatcher's unboxing of the model's arrays), each
tree in its own process, the two timed in turn round after round, best of the
rounds; CPU time, not wall, so that other load on the machine counts less.
"""
from __future__ import annotations

import os
import subprocess
import sys
import timeit

import numpy as np

from fe2flex.dynamics import Dynamics, WheelDrive, numba_available
from fe2flex.model import FlexModel, WheelCluster

N_VALUES = (0, 10, 20, 50, 100, 200, 400)


def pyramid(K: int = 4, beta: float = np.deg2rad(54.74)) -> WheelCluster:
    phi = np.arange(K) * 2 * np.pi / K
    g = np.column_stack((np.sin(beta) * np.cos(phi), np.sin(beta) * np.sin(phi), np.full(K, np.cos(beta))))
    s0 = np.column_stack((-np.sin(phi), np.cos(phi), np.zeros(K)))
    pos = 0.5 * np.column_stack((np.cos(phi), np.sin(phi), np.zeros(K)))
    return WheelCluster(position=pos, gimbal_axis=g, spin_axis=s0, mass=np.full(K, 5.0), Yg=np.full(K, 0.02),
                        Ys=np.full(K, 0.06), Yt=np.full(K, 0.03), Iws=np.full(K, 0.05), kind=("vscmg",) * K)


def synthetic_model(N: int, seed: int = 0) -> FlexModel:
    rng = np.random.default_rng(seed)
    G = rng.normal(size=(N, 3, 3)) * 0.3
    P = rng.normal(size=(N, N, 3)) * 0.05
    H = rng.normal(size=(N, N, 3, 3)) * 0.05
    w = 2 * np.pi * np.linspace(0.5, 50.0, N)
    model = FlexModel(mass=500.0, first_moment=np.zeros(3), inertia=np.diag([400.0, 350.0, 300.0]),
                      frequency=w / (2 * np.pi), modal_mass=np.eye(N), modal_stiffness=np.diag(w ** 2),
                      modal_damping=np.diag(2 * 0.005 * w), L=rng.normal(size=(N, 3)) * 0.5,
                      S=rng.normal(size=(N, 3)) * 0.5, G=G + G.transpose(0, 2, 1), P=P - P.transpose(1, 0, 2),
                      H=H + H.transpose(1, 0, 3, 2))
    return model.with_wheels(pyramid())


def time_rhs(dyns: dict, y: np.ndarray, rounds: int = 25) -> dict:
    """Best per-call time (us) of each dyn.rhs: the configurations are timed in
    turn, round after round, so a burst of load on the machine hits them alike."""
    number = {}
    for name, dyn in dyns.items():
        dyn.rhs(0.0, y)
        one = timeit.timeit(lambda: dyn.rhs(0.0, y), number=3) / 3
        number[name] = max(3, int(0.01 / max(one, 1e-7)))
    best = {name: np.inf for name in dyns}
    for _ in range(rounds):
        for name, dyn in dyns.items():
            t = timeit.timeit(lambda: dyn.rhs(0.0, y), number=number[name]) / number[name]
            best[name] = min(best[name], t * 1e6)
    return best


def main(n_values=N_VALUES) -> list[dict]:
    rows = []
    has_numba = numba_available()
    for N in n_values:
        model = synthetic_model(N)
        K = model.n_wheels
        drive = WheelDrive(["torque"] * K, ["torque"] * K,
                           lambda t, y, v=np.full(K, 0.01): (v, v))
        rng = np.random.default_rng(1)
        fast = "numba" if has_numba else "numpy"
        dyns = {f"{form}-{be}": Dynamics(model, drive, formulation=form, backend=b)
                for form in ("explicit", "coupled") for be, b in (("numpy", "numpy"), ("numba", fast))}
        lay = dyns["explicit-numpy"].layout
        y = lay.pack(omega=rng.normal(size=3) * 0.1, eps=rng.normal(size=N) * 1e-3,
                     eps_dot=rng.normal(size=N) * 1e-2, gimbal_angle=rng.uniform(-1, 1, K),
                     gimbal_rate=rng.normal(size=K) * 0.1, wheel_speed=np.full(K, 300.0),
                     velocity=rng.normal(size=3) * 0.01)
        row = {"N": N, **time_rhs(dyns, y)}
        rows.append(row)
        print_row(row, header=len(rows) == 1)
    return rows


COLUMNS = ("explicit-numpy", "coupled-numpy", "explicit-numba", "coupled-numba")


def print_row(row: dict, header: bool = False) -> None:
    if header:
        print("us per right-hand side; ratio = coupled / explicit with the same backend")
        print(f"{'N':>5} " + " ".join(f"{c:>15}" for c in COLUMNS) + f" {'ratio numpy':>12} {'ratio numba':>12}")
    print(f"{row['N']:>5} " + " ".join(f"{row[c]:>15.1f}" for c in COLUMNS)
          + f" {row['coupled-numpy'] / row['explicit-numpy']:>12.1f}"
          f" {row['coupled-numba'] / row['explicit-numba']:>12.1f}", flush=True)


def compiled_cpu_us(N: int, evaluations: int = 20000, repeats: int = 5) -> float:
    """Best CPU time (us) of one explicit-kernel evaluation called from compiled
    code, on the synthetic model with N modes (the fe2flex on sys.path)."""
    import time

    from numba import njit

    from fe2flex.dynamics.fast import workspace

    model = synthetic_model(N)
    K = model.n_wheels
    drive = WheelDrive(["torque"] * K, ["torque"] * K, lambda t, y, v=np.full(K, 0.01): (v, v))
    dyn = Dynamics(model, drive, formulation="explicit", backend="numba")
    rng = np.random.default_rng(1)
    y = dyn.layout.pack(omega=rng.normal(size=3) * 0.1, eps=rng.normal(size=N) * 1e-3,
                        eps_dot=rng.normal(size=N) * 1e-2, gimbal_angle=rng.uniform(-1, 1, K),
                        gimbal_rate=rng.normal(size=K) * 0.1, wheel_speed=np.full(K, 300.0))
    kernel, m, nacc = dyn.compiled_rhs()
    u = np.full(2 * K + 6 + N, 0.01)
    acc, out, w = np.empty(nacc), np.empty(dyn.layout.size), workspace(m)

    @njit
    def sweep(y, u, m, w, out, acc, n):
        s = 0.0
        for _ in range(n):
            y[10] += 1e-12          # a new state each time: nothing can be hoisted out
            kernel(y, u, m, w, out, acc)
            s += out[10]
        return s

    sweep(y, u, m, w, out, acc, 10)
    best = np.inf
    for _ in range(repeats):
        t0 = time.process_time()
        sweep(y, u, m, w, out, acc, evaluations)
        best = min(best, (time.process_time() - t0) / evaluations)
    return best * 1e6


def _tree_cpu_us(root: str, N: int) -> float:
    """compiled_cpu_us in a fresh process with root's fe2flex first on sys.path."""
    code = (f"import sys; sys.path[:0] = [{root!r}, {os.path.dirname(os.path.abspath(__file__))!r}]; "
            f"import bench_rhs; print(bench_rhs.compiled_cpu_us({N}))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root)
    if res.returncode != 0:
        raise SystemExit(f"{root}: {res.stderr.strip().splitlines()[-1] if res.stderr.strip() else res.returncode}")
    return float(res.stdout.split()[-1])


def baseline(base: str, n_values, rounds: int = 3) -> None:
    """This checkout against base, side by side (module docstring)."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    print("CPU us per compiled explicit evaluation (best of rounds, each tree in its own process)")
    print(f"{'N':>5} {'baseline':>10} {'this':>10} {'this/baseline':>14}")
    for N in n_values:
        for root in (base, here):        # compile (or load) each tree's kernels first
            _tree_cpu_us(root, N)
        best = {base: np.inf, here: np.inf}
        for _ in range(rounds):
            for root in (base, here):
                best[root] = min(best[root], _tree_cpu_us(root, N))
        print(f"{N:>5} {best[base]:>10.2f} {best[here]:>10.2f} {best[here] / best[base]:>14.2f}", flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--baseline"]:
        baseline(args[1], tuple(int(a) for a in args[2:]) or (0, 12, 50))
    else:
        main(tuple(int(a) for a in args) or N_VALUES)
