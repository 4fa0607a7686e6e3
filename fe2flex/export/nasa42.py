"""An fe2flex model as the numbers of a flexible body 0 of NASA GSFC's 42
simulator (docs/42.md says what 42 does with them).

The mapping follows 42's own reading of its flex file (``InitFlexModes`` in
42's Source/42init.c) and its equations of motion (``KaneNBodyEOM`` and the
``Find*``/``Augment*`` routines in Source/42dynamics.c):

- 42's body-0 frame has its origin at the body's mass centre: the rigid
  block of 42's mass matrix has no first-moment coupling for body 0 (the
  ``Augment*`` routines start at body 1), so the model is first moved to its
  undeformed centre of mass c (docs/theory.md §2.6: J' = J - M(|c|^2 1 - c c^T),
  S' = S - c x L, G' = G - (2 (L.c) 1 - L c^T - c L^T)); "Pos of CM" is then 0.
- MOI = diag(J'); POI = (-J'_xy, -J'_xz, -J'_yz): 42 stores I[0][1] = -POI[0].
- Mf, Kf, Cf = m, k, c; Pf[:, i] = L_i; Hf[:, i] = S_i.
- L[a][b][i] = int r_a phi_i,b dm = 1/4 tr(G_i) d_ab - 1/2 G_i[a,b] - 1/2 [S_i x][a,b]
  (the symmetric part from G_i, the antisymmetric one from S_i).
- N[a][b][i][k] = int phi_i,a phi_k,b dm = 1/2 tr(H_ik) d_ab - H_ik[a,b]
  (= 1/2 tr H_ik d_ab - sym(H_ik) - 1/2 [P_ik x]: H_ik's antisymmetric part is
  1/2 [P_ik x]). 42 builds Qf[0][i][k] = N[2][1][i][k] - N[1][2][i][k] = -P_ik,x,
  so the index order i, k matters.
- Nodes: 42 maps a node's force through PSI (3, Nf), translation of the mode
  shapes at the node, and its torque through THETA (3, Nf), their small
  rotation. The model file keeps the mode shapes at its surface points only
  (/mesh/surface), as translations: PSI comes from there, THETA is not known
  and is written as zero (docs/42.md).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError, ParameterError
from ..model import FlexModel, skew


@dataclass(frozen=True)
class Node42:
    """One analysis node of body 0: comment, location (3,) m from the mass
    centre in body axes, PSI (3, N) and THETA (3, N) (42's [axis][mode] order)."""

    comment: str
    location: np.ndarray
    psi: np.ndarray
    theta: np.ndarray


@dataclass(frozen=True)
class Body42:
    """The numbers 42 reads for body 0, in 42's index order (docs/42.md).

    mass kg; moi (3,) kg m^2 = (Ixx, Iyy, Izz) about the mass centre; poi (3,)
    kg m^2 = (Ixy, Ixz, Iyz) as 42 reads them (-J_xy, -J_xz, -J_yz); pos_cm (3,)
    m, always 0 (see the module docstring); Mf, Kf, Cf (N, N); Pf, Hf (3, N);
    L (3, 3, N); Nten (3, 3, N, N) (42's N); x0, u0 (N,) initial modal
    displacements and rates; nodes; shift (3,) m, where the mass centre lay
    from the model's origin O; omega (N,) rad/s, 42's sqrt(Kf_ii / Mf_ii)."""

    mass: float
    moi: np.ndarray
    poi: np.ndarray
    pos_cm: np.ndarray
    Mf: np.ndarray
    Kf: np.ndarray
    Cf: np.ndarray
    Pf: np.ndarray
    Hf: np.ndarray
    L: np.ndarray
    Nten: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    nodes: tuple
    shift: np.ndarray
    omega: np.ndarray

    @property
    def n_modes(self) -> int:
        return self.Mf.shape[0]

    @property
    def max_step(self) -> float:
        """The largest DTSIM (s) 42 accepts: it exits when pi / omega_i < DTSIM
        for any mode (InitFlexModes); inf without modes."""
        w = self.omega[self.omega > 0]
        return float(np.pi / w.max()) if w.size else float("inf")

    @property
    def suggested_step(self) -> float:
        """42's own suggestion in that message: 0.2 * 2 pi / omega_max (five
        samples a cycle), s."""
        w = self.omega[self.omega > 0]
        return float(0.2 * 2 * np.pi / w.max()) if w.size else float("inf")


def modal_integral_L(G: np.ndarray, S: np.ndarray) -> np.ndarray:
    """42's L (3, 3, N), L[a][b][i] = int r_a phi_i,b dm, from G (N,3,3) and S (N,3)."""
    one = np.eye(3)
    Li = (0.25 * np.trace(G, axis1=1, axis2=2)[:, None, None] * one - 0.5 * G
          - 0.5 * np.array([skew(s) for s in S]).reshape(-1, 3, 3))
    return np.ascontiguousarray(Li.transpose(1, 2, 0))


def modal_integral_N(H: np.ndarray) -> np.ndarray:
    """42's N (3, 3, N, N), N[a][b][i][k] = int phi_i,a phi_k,b dm, from H (N,N,3,3)."""
    tr = np.trace(H, axis1=2, axis2=3)
    Nik = 0.5 * tr[:, :, None, None] * np.eye(3) - H
    return np.ascontiguousarray(Nik.transpose(2, 3, 0, 1))


def node_shapes(model: FlexModel, points=(), near=()) -> list[Node42]:
    """Nodes at surface points given by index (0-based into /mesh/surface/points)
    or nearest to locations (3,) m in the model's body axes about O. The model
    must already be about its mass centre only for the locations it reports;
    indices and nearness are taken in ``model``'s own frame."""
    if not points and not near:
        return []
    surf = model.surface
    if surf is None:
        raise ParameterError("nodes", "the model file has no /mesh/surface, so no mode shapes at points "
                             "(extract without --no-surface)")
    ns = surf.points.shape[0]
    chosen = []
    for p in points:
        if not 0 <= int(p) < ns:
            raise ParameterError("nodes", f"surface point {p} out of range (the surface has {ns} points, 0-based)")
        chosen.append((int(p), f"surface point {int(p)}"))
    for x in near:
        j, dist = surf.nearest(x, "near")
        chosen.append((j, f"surface point {j}, {dist:.3g} m from the asked point"))
    N = model.n_modes
    return [Node42(comment, surf.points[j].copy(), np.ascontiguousarray(surf.mode_shapes[:, j, :].T),
                   np.zeros((3, N))) for j, comment in chosen]


def body0(model: FlexModel, points=(), near=(), x0=None, u0=None) -> Body42:
    """The 42 body-0 numbers of ``model`` (moved to its mass centre first) with
    analysis nodes at the surface points ``points`` (indices) and nearest to
    ``near`` (locations from the model's origin O, m); x0, u0 (N,) the initial
    modal displacements and rates (zero by default)."""
    c = model.centre_of_mass
    nodes_about_o = node_shapes(model, points, near)
    m = model.translated(c)
    nodes = tuple(Node42(n.comment, n.location - c, n.psi, n.theta) for n in nodes_about_o)
    N = m.n_modes
    J = m.inertia
    kd, md = np.diag(m.modal_stiffness), np.diag(m.modal_mass)
    if N and np.any(md <= 0):
        raise ModelError("modes.modal_mass: a diagonal entry is not positive (42 divides by it)")
    zero = np.zeros(N)
    x0 = zero if x0 is None else np.asarray(x0, dtype=float)
    u0 = zero if u0 is None else np.asarray(u0, dtype=float)
    for name, v in (("x0", x0), ("u0", u0)):
        if v.shape != (N,):
            raise ParameterError(name, f"shape {v.shape}, expected ({N},) for N = {N} modes")
    return Body42(
        mass=float(m.mass), moi=np.diag(J).copy(), poi=-np.array([J[0, 1], J[0, 2], J[1, 2]]),
        pos_cm=np.zeros(3), Mf=m.modal_mass.copy(), Kf=m.modal_stiffness.copy(), Cf=m.modal_damping.copy(),
        Pf=np.ascontiguousarray(m.L.T), Hf=np.ascontiguousarray(m.S.T), L=modal_integral_L(m.G, m.S),
        Nten=modal_integral_N(m.H), x0=x0, u0=u0, nodes=nodes, shift=c,
        omega=np.sqrt(np.clip(kd, 0, None) / md) if N else zero)
