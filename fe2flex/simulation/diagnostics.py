"""What a run says about the model: the drift of the conserved quantities of
MODEL.md section 6, each against a pass/fail threshold, and the linear-range
check of the deformation (schemas/scenario.md, "Checks").

Relative drift = max over the run of |X(t) - X(0)| / scale, with the scales:

- P: max(max_t |P(t)|, sqrt(2 M T_max));
- H: max(max_t |H(t)|, sqrt(2 J_max T_max)), J_max the largest principal inertia about O;
- E - E0 - W: max over the run of max(E(t), |W(t)|).

Why these: a run that starts at rest and is spun up by its motors has H = P = 0 and
E0 = 0, so the drift of a conserved quantity needs a scale the run itself shows.
For a rigid body |h| = |J omega| <= sqrt(J_max) sqrt(omega^T J omega) = sqrt(2 J_max T)
(and |p| = sqrt(2 M T) in translation), so a drift small against sqrt(2 J_max T_max)
is small against any momentum the run's motion could carry. For the energy, E >= 0
and W is the energy the motors, damping and loads put in or took out: an error
small against the larger of the two is small against every energy in the run.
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


def conservation_checks(traj, model, momentum_threshold: float, energy_threshold: float) -> list[Check]:
    """The drifts of H, P and E - E0 - W over ``traj`` (see the module docstring)."""
    T = traj.kinetic_energy if traj.kinetic_energy is not None else traj.energy
    T_max = float(np.max(T)) if T.size else 0.0
    J_max = float(np.max(np.linalg.eigvalsh(model.inertia)))
    # what the hypothesis conserves (fe2flex.dynamics.hypotheses: holding O takes
    # away P; the linearised models keep at most E): the rest is reported, not judged
    applies = hypothesis(traj.hypotheses).conserves
    out = []
    for name, label, X, mass, units in (
            ("angular_momentum", "H", traj.angular_momentum, J_max, "N m s"),
            ("linear_momentum", "P", traj.linear_momentum, model.mass, "N s")):
        err = float(np.max(np.linalg.norm(X - X[0], axis=1)))
        scale = max(float(np.max(np.linalg.norm(X, axis=1))), float(np.sqrt(2.0 * mass * T_max)))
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
    """The linear-range check (u = sum_i phi_i eps_i on /mesh/surface, MODEL.md
    section 1) or None when the model has no surface or no modes."""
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
