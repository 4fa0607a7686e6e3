"""Which integrator ``integrator = "auto"`` runs: "stiff" for an undriven run
whose top mode bounds DOP853's step more tightly than the rest of the motion
does, else "DOP853" (docs/theory.md §9.5). numpy only: choosing compiles nothing.
"""
from __future__ import annotations

import math

import numpy as np

#: DOP853 is stable on an undamped mode for h omega <= this (its stability function
#: on the imaginary axis, docs/theory.md §9.1; tests/test_stiff_integrator.py)
DOP853_IMAGINARY_LIMIT = 5.96


def coupled_top_frequency(dyn) -> float:
    """The largest frequency (rad/s) of the modes with the platform free, at rest and
    undeformed: k phi = w² M_eff phi with M_eff = m − [L; S]^T R^-1 [L; S]
    (docs/theory.md §9.2; the wheels' own inertias left out). 0 without modes."""
    C = dyn.C
    N = C.N
    if N == 0:
        return 0.0
    m, k = np.asarray(C.m, float).reshape(N, N), np.asarray(C.k, float).reshape(N, N)
    L, S = np.asarray(C.L, float).reshape(N, 3), np.asarray(C.S, float).reshape(N, 3)
    c0 = np.asarray(C.c0, float)
    cx = np.array([[0.0, -c0[2], c0[1]], [c0[2], 0.0, -c0[0]], [-c0[1], c0[0], 0.0]])
    if dyn.hyp.translation:
        R = np.block([[C.M * np.eye(3), -cx], [cx, np.asarray(C.J, float)]])
        LS = np.hstack([L, S])
    else:
        R, LS = np.asarray(C.J, float), S
    Meff = m - LS @ np.linalg.solve(R, LS.T)
    w2 = np.linalg.eigvals(np.linalg.solve(Meff, k)).real
    return float(math.sqrt(max(w2.max(), 0.0)))


def choose(dyn, scenario, shortest_segment: float | None = None) -> tuple[str, str]:
    """("stiff" or "DOP853", the reason in one line) for the Dynamics ``dyn`` and
    the fitted ``scenario`` (docs/theory.md §9.5); shortest_segment s: the
    shortest stretch the integrator restarts over (default: between the
    scenario's input breakpoints; a closed loop passes its sample period)."""
    w_max = coupled_top_frequency(dyn)
    if w_max == 0.0:
        return "DOP853", "auto: DOP853 (no modes)"
    if scenario.inputs or scenario.controller is not None:
        return "DOP853", ("auto: DOP853, the run is driven (inputs or a controller): the stiff scheme integrates "
                          "the free modes exactly, not their forced response (docs/theory.md §9.3, §9.5)")
    duration = float(scenario.duration)
    edges = np.concatenate([[0.0], scenario.breakpoints(), [duration]])
    seg = np.diff(edges)
    seg = seg[seg > 0]
    shortest = min(float(seg.min()) if seg.size else duration, shortest_segment or np.inf)
    omega0 = math.hypot(*np.asarray(scenario.initial["omega"], float))   # no overflow at 1e300
    w_rest = max(omega0, 2 * math.pi / shortest, 2 * math.pi / duration)
    h_stable = DOP853_IMAGINARY_LIMIT / w_max
    h_rest = float(scenario.rtol) ** 0.125 / w_rest
    why = (f"DOP853's stability bound {h_stable:.3g} s on the top mode ({w_max / (2 * math.pi):.4g} Hz) against "
           f"the step {h_rest:.3g} s the rest of the motion needs at rtol {float(scenario.rtol):g} "
           f"(docs/theory.md §9.5)")
    if h_stable < h_rest:
        return "stiff", "auto: stiff, " + why
    return "DOP853", "auto: DOP853, " + why
