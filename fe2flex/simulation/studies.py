"""Studies of several runs of one scenario against a reference run: modal
truncation (the first n modes against all of them) and the simpler models of
MODEL.md section 7 against the full one.

The error measures, both over the whole run at the output samples:
- omega: max_t |omega_n(t) - omega_ref(t)| (rad/s), and that over max_t |omega_ref(t)|;
- attitude: max_t of the rotation angle of q_n^-1 ⊗ q_ref (rad), 2 atan2(|vec|, |w|).
"""
from __future__ import annotations

import numpy as np

from ..errors import Fe2flexError, ScenarioError
from .run import simulate


def quaternion_product(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """p ⊗ q for scalar-first quaternions (..., 4)."""
    pw, pv = p[..., :1], p[..., 1:]
    qw, qv = q[..., :1], q[..., 1:]
    w = pw * qw - np.sum(pv * qv, axis=-1, keepdims=True)
    v = pw * qv + qw * pv + np.cross(pv, qv)
    return np.concatenate([w, v], axis=-1)


def attitude_error(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """Rotation angle (rad, 0..pi) of q^-1 ⊗ q_ref, per sample (nt,)."""
    conj = q * np.array([1.0, -1.0, -1.0, -1.0])
    d = quaternion_product(conj, q_ref)
    return 2.0 * np.arctan2(np.linalg.norm(d[..., 1:], axis=-1), np.abs(d[..., 0]))


def response_error(traj, ref) -> dict:
    """The omega and attitude errors of ``traj`` against ``ref`` (same times)."""
    if traj.time.shape != ref.time.shape or not np.allclose(traj.time, ref.time):
        raise Fe2flexError("response_error: the runs have different output times")
    dw = float(np.max(np.linalg.norm(traj.omega - ref.omega, axis=1)))
    wmax = float(np.max(np.linalg.norm(ref.omega, axis=1)))
    return {"omega_error": dw, "omega_relative": dw / wmax if wmax > 0 else (0.0 if dw == 0 else float("inf")),
            "attitude_error": float(np.max(attitude_error(traj.quaternion, ref.quaternion)))}


def parse_list(text: str, option: str) -> list[str]:
    items = [s.strip() for s in str(text).split(",") if s.strip()]
    if not items:
        raise ScenarioError(f"{option}: empty list")
    return items


def mode_counts(text: str, N: int) -> tuple[list[int], list[str]]:
    """'1,2,4,8,all' -> sorted distinct mode counts <= N, and notes on what was skipped."""
    counts, notes = [], []
    for item in parse_list(text, "--truncation"):
        if item == "all":
            n = N
        else:
            try:
                n = int(item)
            except ValueError:
                raise ScenarioError(f"--truncation: {item!r} is not a mode count or 'all'") from None
            if n < 0:
                raise ScenarioError(f"--truncation: {n} is negative")
            if n > N:
                notes.append(f"--truncation: {n} modes skipped, the model has N = {N}")
                continue
        if n not in counts:
            counts.append(n)
    return sorted(counts), notes


def truncation_study(model, scenario, counts, reference=None) -> list[dict]:
    """For each n in ``counts``: the run with the first n modes (eps, eps_dot and
    modal loads truncated too) against ``reference`` (the run with all modes,
    computed when not given), with the cumulative effective-mass fractions at n.
    Returns one dict per n: n, omega_error, omega_relative, attitude_error,
    mass_fraction (3,), inertia_fraction (3,), n_rhs, wall_time."""
    sc = scenario.fitted(model)
    ref = reference if reference is not None else simulate(model, sc)
    tf, rf = model.effective_mass_fractions()
    rows = []
    for n in counts:
        if n == model.n_modes:
            traj = ref
        else:
            traj = simulate(model.select_modes(range(n)), sc.truncated(n))
        row = {"n": int(n), **response_error(traj, ref),
               "mass_fraction": (tf[n - 1] if n > 0 else np.zeros(3)).tolist(),
               "inertia_fraction": (rf[n - 1] if n > 0 else np.zeros(3)).tolist(),
               "n_rhs": traj.n_rhs, "wall_time": traj.wall_time}
        rows.append(row)
    return rows


def hypothesis_comparison(model, scenario, hypotheses, reference=None) -> list[dict]:
    """Each hypothesis of MODEL.md section 7 run on the scenario against the full
    model (``reference``, computed when not given). A hypothesis the model does not
    fit gives a row with ``error`` (the message) instead of figures."""
    sc = scenario.fitted(model)
    ref = reference if reference is not None else simulate(model, sc, hypotheses="full")
    rows = []
    for h in hypotheses:
        if h == "full":
            traj = ref
        else:
            try:
                traj = simulate(model, sc, hypotheses=h)
            except Fe2flexError as e:
                rows.append({"hypotheses": h, "error": str(e)})
                continue
        rows.append({"hypotheses": h, **response_error(traj, ref), "n_rhs": traj.n_rhs,
                     "wall_time": traj.wall_time})
    return rows
