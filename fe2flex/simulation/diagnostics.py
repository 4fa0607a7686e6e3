"""What a run says about the model: the drift of the conserved quantities of
docs/theory.md §6, each against a pass/fail threshold, and the linear-range
check of the deformation (schemas/scenario.md, "Checks").

Relative drift = max over the run of |X(t) - X(0)| / scale, with the scales:

- P: the largest linear momentum any part of the system carries at one time,
  max_t (M |v| + (|c0| + sqrt(M tr(J) / 2)) |omega| + |L^T epsdot|), or max_t |P|
  if larger; sqrt(M tr(J) / 2) |omega| bounds sum_i m_i |omega x r_i| (Cauchy-
  Schwarz, tr(J) = 2 sum_i m_i r_i^2), the momenta of the platform's parts as it
  turns about O, which cancel in P when O is the mass centre (without it, a body
  tumbling about its mass centre had a scale of round-off, 4e-13 N s on the free
  plate, and a round-off error of 4e-15 N s failed the check);
- H: the same for angular momentum, max_t (|J omega| + sum_j (Yg_j |gammadot_j| +
  Iws_j |Omega_j|) + |S^T epsdot| + |R| |P|), or max_t |H| if larger;
- E - E0 - W: max over the run of max(E(t), |W(t)|).

Why these: a run that starts at rest and is spun up by its motors has H = P = 0 and
E0 = 0, and a run whose wheels cancel each other has a total much smaller than
what its parts carry; the integrator's error scales with what the parts carry
(each is a state it integrates), so a drift small against that is the honest
figure, and one against |H0| alone could be 0/0 or flatter the run by nothing.
For the energy, E >= 0 and W is the energy the motors, damping and loads put in
or took out: an error small against the larger of the two is small against every
energy in the run.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.hypotheses import hypothesis


@dataclass(frozen=True)
class Check:
    """One conservation figure: drift (relative), threshold, scale (its unit),
    absolute (max |error|, same unit); passed is None when it does not apply."""

    name: str
    label: str
    drift: float
    threshold: float
    scale: float
    absolute: float
    units: str
    applies: bool

    @property
    def passed(self) -> bool | None:
        return (self.drift <= self.threshold) if self.applies else None

    def to_dict(self) -> dict:
        return {"name": self.name, "label": self.label, "drift": self.drift, "threshold": self.threshold,
                "scale": self.scale, "absolute": self.absolute, "units": self.units,
                "applies": self.applies, "passed": self.passed}


def _relative(absolute: float, scale: float) -> float:
    if absolute == 0.0:
        return 0.0
    return absolute / scale if scale > 0.0 else float("inf")


def momentum_scales(traj, model) -> tuple[float, float]:
    """(P scale N s, H scale N m s) of ``traj``: the largest momentum the parts of
    the system carry at one time (see the module docstring)."""
    w = model.wheels
    v = np.linalg.norm(traj.velocity, axis=1)
    om = np.linalg.norm(traj.omega, axis=1)
    turning = np.linalg.norm(model.first_moment) + np.sqrt(model.mass * max(np.trace(model.inertia), 0.0) / 2)
    P_parts = model.mass * v + turning * om + np.linalg.norm(traj.eps_dot @ model.L, axis=1)
    H_parts = (np.linalg.norm(traj.omega @ model.inertia, axis=1)
               + np.abs(traj.gimbal_rate) @ w.Yg + np.abs(traj.wheel_speed) @ w.Iws
               + np.linalg.norm(traj.eps_dot @ model.S, axis=1)
               + np.linalg.norm(traj.position, axis=1) * np.linalg.norm(traj.linear_momentum, axis=1))
    P = max(float(np.max(P_parts)), float(np.max(np.linalg.norm(traj.linear_momentum, axis=1))))
    H = max(float(np.max(H_parts)), float(np.max(np.linalg.norm(traj.angular_momentum, axis=1))))
    return P, H


def conservation_checks(traj, model, momentum_threshold: float, energy_threshold: float,
                        external_loads: bool = False) -> list[Check]:
    """The drifts of H, P and E - E0 - W over ``traj`` (see the module docstring).
    ``external_loads``: the run had an external force or torque, so H and P are
    not conserved (their checks do not apply; modal forces leave them alone)."""
    P_scale, H_scale = momentum_scales(traj, model)
    # what the hypothesis conserves (fe2flex.dynamics.hypotheses: holding O takes
    # away P; the linearised models keep at most E): the rest is reported, not judged
    applies = hypothesis(traj.hypotheses).conserves
    if external_loads:
        applies = tuple(a for a in applies if a == "energy")
    out = []
    for name, label, X, scale, units in (
            ("angular_momentum", "H", traj.angular_momentum, H_scale, "N m s"),
            ("linear_momentum", "P", traj.linear_momentum, P_scale, "N s")):
        err = float(np.max(np.linalg.norm(X - X[0], axis=1)))
        out.append(Check(name, label, _relative(err, scale), momentum_threshold, scale, err, units,
                         name in applies))
    resid = traj.energy - traj.energy[0] - traj.work
    err = float(np.max(np.abs(resid)))
    scale = float(np.max(np.maximum(traj.energy, np.abs(traj.work))))
    out.append(Check("energy", "E - E0 - W", _relative(err, scale), energy_threshold, scale, err, "J",
                     "energy" in applies))
    return out


@dataclass(frozen=True)
class LinearRange:
    """The largest surface displacement over the run against the surface's
    characteristic length L_c (m): max_ratio = max_t max_points |u| / L_c;
    time_of_max s; first_exceeded s (None when never above limit)."""

    limit: float
    characteristic_length: float
    max_displacement: float
    max_ratio: float
    time_of_max: float
    first_exceeded: float | None

    @property
    def exceeded(self) -> bool:
        return self.first_exceeded is not None

    def message(self) -> str:
        return (f"deformation leaves the linear range: largest surface displacement "
                f"{self.max_displacement:.3g} m = {100 * self.max_ratio:.1f} % of the characteristic length "
                f"{self.characteristic_length:.3g} m (limit {100 * self.limit:.0f} %), first at "
                f"t = {self.first_exceeded:.6g} s, largest at t = {self.time_of_max:.6g} s")

    def to_dict(self) -> dict:
        return {"limit": self.limit, "characteristic_length": self.characteristic_length,
                "max_displacement": self.max_displacement, "max_ratio": self.max_ratio,
                "time_of_max": self.time_of_max, "first_exceeded": self.first_exceeded,
                "exceeded": self.exceeded}


def linear_range(traj, model, limit: float = 0.1, chunk: int = 256) -> LinearRange | None:
    """The linear-range check (u = sum_i phi_i eps_i on /mesh/surface, docs/theory.md
    §1.2) or None when the model has no surface or no modes."""
    surf = model.surface
    if surf is None or traj.eps.shape[1] == 0 or len(surf.points) == 0:
        return None
    Lc = surf.characteristic_length
    N = traj.eps.shape[1]
    shapes = surf.mode_shapes[:N].reshape(N, -1)  # (N, ns*3)
    umax = np.empty(traj.n_samples)
    for a in range(0, traj.n_samples, chunk):  # bounded memory: (chunk, ns, 3) at a time
        u = (traj.eps[a:a + chunk] @ shapes).reshape(-1, len(surf.points), 3)
        umax[a:a + chunk] = np.max(np.linalg.norm(u, axis=2), axis=1)
    ratio = umax / Lc if Lc > 0 else np.full_like(umax, np.inf)
    k = int(np.argmax(ratio))
    over = np.nonzero(ratio > limit)[0]
    return LinearRange(limit, Lc, float(umax[k]), float(ratio[k]), float(traj.time[k]),
                       float(traj.time[over[0]]) if over.size else None)
