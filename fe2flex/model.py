"""The flexible-spacecraft data model: structural invariants, wheels, surface mesh.

Plain arrays, no I/O. Symbols and units follow docs/theory.md §2.1. Index order is
mode first: ``L[i]`` is L_i, ``P[i, k]`` is P_ik, ``H[i, k]`` is the 3x3 block H_ik.

Convention (format v1): ``mass``, ``first_moment`` and ``inertia`` describe the
whole spacecraft with every wheel assembly taken as a point mass at its
``position`` (docs/theory.md §1.3: a point mass at w_j moving with the
platform). The assemblies' own inertia about their centres,
I_j(gamma) = Yg g g^T + Ys s s^T + Yt t t^T, is *not* in ``inertia``: it turns
with the gimbal and the dynamics adds it (docs/theory.md §3.2, J_T).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from .errors import ModelError, ParameterError

#: the wheel-assembly kinds (docs/theory.md §1.3): reaction wheel, control moment
#: gyroscope, variable-speed CMG; every other list of them is this one
WHEEL_KINDS = ("rw", "cmg", "vscmg")

#: |A A^T - 1| (largest entry) below which a 3x3 matrix counts as orthonormal
ROTATION_TOLERANCE = 1e-9


def _arr(name: str, value, shape: tuple, dtype=float) -> np.ndarray:
    a = np.asarray(value, dtype=dtype)
    if a.shape != shape:
        raise ModelError(f"{name}: shape {a.shape}, expected {shape}")
    if dtype is float and not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise ModelError(f"{name}: non-finite value at index {tuple(int(b) for b in bad)}")
    a = a.copy()
    a.setflags(write=False)
    return a


def rotation_defect(A) -> str | None:
    """None when A (3,3) is a proper rotation (A A^T = 1 to ROTATION_TOLERANCE,
    det A = +1: body axes must keep their handedness, docs/theory.md §1.1), else
    what is wrong with it, e.g. "not a proper rotation (|A A^T - 1| = 0.02,
    det = -1)", for the caller to prefix with the name it knows the matrix by."""
    A = np.asarray(A, dtype=float)
    if A.shape != (3, 3):
        return f"shape {A.shape}, expected (3, 3)"
    if not np.all(np.isfinite(A)):
        return "contains a non-finite value"
    err = float(np.abs(A @ A.T - np.eye(3)).max())
    det = float(np.linalg.det(A))
    if err > ROTATION_TOLERANCE or det < 0:
        return f"not a proper rotation (|A A^T - 1| = {err:.3g}, det = {det:.6g})"
    return None


def skew(x: np.ndarray) -> np.ndarray:
    """The matrix x^ with x^ y = x × y (docs/theory.md §1.4)."""
    return np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])


@dataclass(frozen=True)
class WheelCluster:
    """K wheel assemblies (reaction wheels, CMGs, VSCMGs) fixed to the platform.

    position (K,3) m, w_j from O in body axes; gimbal_axis (K,3) unit g_j;
    spin_axis (K,3) unit s0_j at gimbal angle 0 (orthogonal to g_j); mass (K,) kg;
    Yg, Ys, Yt (K,) kg m^2 assembly inertia about g, s, t through its centre;
    Iws (K,) kg m^2 the wheel's spin inertia; kind: "rw" | "cmg" | "vscmg".
    """

    position: np.ndarray
    gimbal_axis: np.ndarray
    spin_axis: np.ndarray
    mass: np.ndarray
    Yg: np.ndarray
    Ys: np.ndarray
    Yt: np.ndarray
    Iws: np.ndarray
    kind: tuple[str, ...]

    def __post_init__(self):
        K = len(self.kind)
        object.__setattr__(self, "kind", tuple(str(k) for k in self.kind))
        for name in ("position", "gimbal_axis", "spin_axis"):
            object.__setattr__(self, name, _arr(f"wheels.{name}", getattr(self, name), (K, 3)))
        for name in ("mass", "Yg", "Ys", "Yt", "Iws"):
            object.__setattr__(self, name, _arr(f"wheels.{name}", getattr(self, name), (K,)))
        for j, k in enumerate(self.kind):
            if k not in WHEEL_KINDS:
                raise ModelError(f"wheels.kind[{j}]: {k!r} is not one of {', '.join(WHEEL_KINDS)}")
        for j in range(K):
            for name in ("gimbal_axis", "spin_axis"):
                n = np.linalg.norm(getattr(self, name)[j])
                if abs(n - 1.0) > 1e-9:
                    raise ModelError(f"wheels.{name}[{j}]: norm {n:.12g}, expected a unit vector")
            d = float(self.gimbal_axis[j] @ self.spin_axis[j])
            if abs(d) > 1e-9:
                raise ModelError(f"wheels[{j}]: gimbal_axis . spin_axis = {d:.3g}, expected 0")
        # computed once: controllers ask for the turned axes at every sample
        t0 = np.cross(self.gimbal_axis, self.spin_axis)
        t0.setflags(write=False)
        object.__setattr__(self, "_transverse", t0)

    @property
    def count(self) -> int:
        return len(self.kind)

    @property
    def transverse_axis(self) -> np.ndarray:
        """t0_j = g_j × s0_j (K,3), the transverse axis at gimbal angle 0."""
        return self._transverse

    def axes_at(self, gamma) -> tuple[np.ndarray, np.ndarray]:
        """Spin and transverse axes s_j, t_j (..., K, 3) at gimbal angles ``gamma``
        (..., K) rad: s = cos(gamma) s0 + sin(gamma) t0, t = -sin(gamma) s0 +
        cos(gamma) t0 (docs/theory.md §1.3)."""
        c, s = np.cos(gamma)[..., None], np.sin(gamma)[..., None]
        return c * self.spin_axis + s * self.transverse_axis, -s * self.spin_axis + c * self.transverse_axis

    def assembly_inertia(self, gamma) -> np.ndarray:
        """sum_j I_j(gamma_j) = sum_j Yg g g^T + Ys s s^T + Yt t t^T (3,3), kg m^2."""
        s, t = self.axes_at(gamma)
        g = self.gimbal_axis
        return (np.einsum("j,ja,jb->ab", self.Yg, g, g) + np.einsum("j,ja,jb->ab", self.Ys, s, s)
                + np.einsum("j,ja,jb->ab", self.Yt, t, t))

    @classmethod
    def empty(cls) -> "WheelCluster":
        z3, z = np.zeros((0, 3)), np.zeros(0)
        return cls(z3, z3, z3, z, z, z, z, z, ())

    def subset(self, index: Sequence[int]) -> "WheelCluster":
        idx = list(index)
        return WheelCluster(*(getattr(self, n)[idx] for n in
                              ("position", "gimbal_axis", "spin_axis", "mass", "Yg", "Ys", "Yt", "Iws")),
                            kind=tuple(self.kind[i] for i in idx))


@dataclass(frozen=True)
class SurfaceMesh:
    """Outer surface for pictures: points (ns,3) m in body axes about O,
    triangles (nt,3) point indices, mode_shapes (N,ns,3) (same units as phi)."""

    points: np.ndarray
    triangles: np.ndarray
    mode_shapes: np.ndarray

    def __post_init__(self):
        p = np.asarray(self.points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3:
            raise ModelError(f"mesh.surface.points: shape {p.shape}, expected (ns, 3)")
        ns = p.shape[0]
        object.__setattr__(self, "points", _arr("mesh.surface.points", p, (ns, 3)))
        t = np.asarray(self.triangles)
        if t.ndim != 2 or t.shape[1] != 3:
            raise ModelError(f"mesh.surface.triangles: shape {t.shape}, expected (nt, 3)")
        t = _arr("mesh.surface.triangles", t, t.shape, dtype=np.int64)
        if t.size and (t.min() < 0 or t.max() >= ns):
            raise ModelError(f"mesh.surface.triangles: index out of range 0..{ns - 1}")
        object.__setattr__(self, "triangles", t)
        m = np.asarray(self.mode_shapes, dtype=float)
        if m.ndim != 3 or m.shape[1:] != (ns, 3):
            raise ModelError(f"mesh.surface.mode_shapes: shape {m.shape}, expected (N, {ns}, 3)")
        object.__setattr__(self, "mode_shapes", _arr("mesh.surface.mode_shapes", m, m.shape))

    @property
    def characteristic_length(self) -> float:
        """Largest extent of the surface's bounding box, m (for the linear-range check)."""
        if len(self.points) == 0:
            return 0.0
        return float(np.max(np.ptp(self.points, axis=0)))

    def nearest(self, location, parameter: str) -> tuple[int, float]:
        """(index, distance m) of the surface point nearest ``location`` (3,) m, body
        axes about O; ParameterError(``parameter``) when that point is further from
        it than the surface's whole size (characteristic_length): a point inside a
        solid body may be half its size from every face, but one further than that
        is in other units (mm for m) or other axes than the model's."""
        x = np.asarray(location, dtype=float)
        d = np.linalg.norm(self.points - x, axis=1)
        i = int(np.argmin(d))
        size = self.characteristic_length
        if d[i] > size:
            raise ParameterError(parameter, f"the surface point nearest {np.round(x, 6).tolist()} m is {d[i]:.3g} m "
                                            f"from it, more than the surface's whole size ({size:.3g} m): give "
                                            f"coordinates in metres, body axes about O (see `fe2flex inspect`)")
        return i, float(d[i])


@dataclass(frozen=True)
class FlexModel:
    """A flexible spacecraft: rigid platform + N assumed modes + K wheels.

    mass () kg; first_moment (3,) kg m (c0 about O); inertia (3,3) kg m^2 (J about O);
    origin (3,) m, O in the input (FE) coordinates; axes (3,3), rows are the body
    axes in FE coordinates; frequency (N,) Hz; modal_mass, modal_stiffness,
    modal_damping (N,N) in kg, N/m, N s/m (per unit eps); L (N,3) kg; S (N,3) kg m;
    G (N,3,3) kg m; P (N,N,3) kg; H (N,N,3,3) kg. See docs/theory.md §2.1.
    """

    mass: float
    first_moment: np.ndarray
    inertia: np.ndarray
    frequency: np.ndarray
    modal_mass: np.ndarray
    modal_stiffness: np.ndarray
    modal_damping: np.ndarray
    L: np.ndarray
    S: np.ndarray
    G: np.ndarray
    P: np.ndarray
    H: np.ndarray
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))
    axes: np.ndarray = field(default_factory=lambda: np.eye(3))
    wheels: WheelCluster = field(default_factory=WheelCluster.empty)
    surface: SurfaceMesh | None = None
    source: str = ""

    def __post_init__(self):
        m = float(np.asarray(self.mass, dtype=float))
        if not np.isfinite(m):
            raise ModelError("structure.mass: non-finite value")
        if m <= 0:  # every figure about the centre of mass divides by it
            raise ModelError(f"structure.mass: {m:.6g} kg, expected > 0")
        object.__setattr__(self, "mass", m)
        f = np.asarray(self.frequency, dtype=float)
        if f.ndim != 1:
            raise ModelError(f"modes.frequency: shape {f.shape}, expected (N,)")
        N = f.shape[0]
        shapes = {
            "first_moment": (3,), "inertia": (3, 3), "origin": (3,), "axes": (3, 3),
            "frequency": (N,), "modal_mass": (N, N), "modal_stiffness": (N, N),
            "modal_damping": (N, N), "L": (N, 3), "S": (N, 3), "G": (N, 3, 3),
            "P": (N, N, 3), "H": (N, N, 3, 3),
        }
        for name, shape in shapes.items():
            object.__setattr__(self, name, _arr(name, getattr(self, name), shape))
        if self.wheels is None:
            object.__setattr__(self, "wheels", WheelCluster.empty())
        if self.surface is not None and self.surface.mode_shapes.shape[0] != N:
            raise ModelError(f"mesh.surface.mode_shapes: {self.surface.mode_shapes.shape[0]} modes, "
                             f"but modes.frequency has N = {N}")

    # -- sizes ---------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        return self.frequency.shape[0]

    @property
    def n_wheels(self) -> int:
        return self.wheels.count

    # -- derived quantities (docs/theory.md §2.7) ------------------------
    @property
    def centre_of_mass(self) -> np.ndarray:
        """Undeformed centre of mass from O, m."""
        return self.first_moment / self.mass

    @property
    def inertia_about_com(self) -> np.ndarray:
        """J about the undeformed centre of mass, kg m^2 (parallel-axis theorem)."""
        d = self.centre_of_mass
        return self.inertia - self.mass * (d @ d * np.eye(3) - np.outer(d, d))

    def principal_inertia(self) -> tuple[np.ndarray, np.ndarray]:
        """Principal moments (ascending, kg m^2) and axes (rows) about the centre of mass."""
        w, v = np.linalg.eigh(self.inertia_about_com)
        return w, v.T

    @property
    def modal_mass_diagonal(self) -> np.ndarray:
        return np.diag(self.modal_mass).copy()

    @property
    def damping_ratio(self) -> np.ndarray:
        """zeta_i = c_ii / (2 sqrt(k_ii m_ii)) (N,); 0 for a mode with k_ii = 0."""
        m = np.diag(self.modal_mass)
        k = np.diag(self.modal_stiffness)
        c = np.diag(self.modal_damping)
        den = 2.0 * np.sqrt(np.clip(k * m, 0.0, None))
        return np.divide(c, den, out=np.zeros_like(c), where=den > 0)

    def effective_mass(self) -> np.ndarray:
        """Translational effective mass of each mode alone, per axis, L_i,a^2 / m_ii
        (N,3), kg (docs/theory.md §2.7). Per mode: these add up to the cumulative
        figure only when the modes are orthogonal (m diagonal)."""
        return self.L ** 2 / np.diag(self.modal_mass)[:, None]

    def effective_inertia(self) -> np.ndarray:
        """Rotational effective inertia of each mode alone about O, per axis,
        S_i,a^2 / m_ii (N,3), kg m^2 (per mode, as effective_mass)."""
        return self.S ** 2 / np.diag(self.modal_mass)[:, None]

    def cumulative_effective_mass(self) -> tuple[np.ndarray, np.ndarray]:
        """The mass (N,3) kg and inertia about O (N,3) kg m^2 the structure shows
        through its first n modes, row n - 1: diag(L_n^T m_n^-1 L_n) and
        diag(S_n^T m_n^-1 S_n), L_n (n,3) the first n rows of L, m_n the leading n x n
        block of the modal mass (docs/theory.md §2.7): the sum of L_i L_i^T / m_ii for
        orthogonal modes, with the whole m otherwise: the rigid translation e_a
        projected on the span of the n modes in the mass inner product. Since the
        Gram matrix [[M, L_n^T], [L_n, m_n]] is positive semi-definite, its Schur
        complement M - diag(L_n^T m_n^-1 L_n) >= 0: the figure never exceeds M (J_aa).

        With m = C C^T (Cholesky, C lower triangular) the leading block is C_n C_n^T,
        and the first n rows of W = C^-1 L are C_n^-1 L_n: one factorisation gives
        every n, the cumulative sums of W^2. A modal mass that is not positive
        definite (a hand-built model) falls back to the pseudo-inverse of each block."""
        m = np.asarray(self.modal_mass, dtype=float)
        N = m.shape[0]
        if N == 0:
            return np.zeros((0, 3)), np.zeros((0, 3))
        try:
            C = np.linalg.cholesky(0.5 * (m + m.T))
        except np.linalg.LinAlgError:
            out = [], []
            for n in range(1, N + 1):
                inv = np.linalg.pinv(m[:n, :n], hermitian=True)
                out[0].append(np.einsum("ia,ik,ka->a", self.L[:n], inv, self.L[:n]))
                out[1].append(np.einsum("ia,ik,ka->a", self.S[:n], inv, self.S[:n]))
            return np.array(out[0]), np.array(out[1])
        W = np.linalg.solve(C, np.concatenate([self.L, self.S], axis=1))
        cum = np.cumsum(W ** 2, axis=0)
        return cum[:, :3], cum[:, 3:]

    def effective_mass_fractions(self) -> tuple[np.ndarray, np.ndarray]:
        """Cumulative effective-mass fractions (N,3) of the first n modes (row n - 1,
        cumulative_effective_mass): translational against M, rotational against
        diag(J about O); at most 1 each, 0 about an axis with J_aa = 0 (all the mass
        on it: nothing to explain). docs/theory.md §2.7."""
        t, r = self.cumulative_effective_mass()
        J = np.broadcast_to(np.diag(self.inertia), r.shape)
        return t / self.mass, np.divide(r, J, out=np.zeros_like(r), where=J > 0)

    # -- transformations (docs/theory.md §2.6) --------------------------------
    def select_modes(self, index: Sequence[int]) -> "FlexModel":
        """A model keeping only the modes ``index`` (0-based, in the given order)."""
        idx = np.asarray(list(index), dtype=int).reshape(-1)
        N = self.n_modes
        if idx.size and (idx.min() < -N or idx.max() >= N):
            raise ModelError(f"select_modes: index out of range for N = {N}")
        ix = np.ix_(idx, idx)
        surface = None
        if self.surface is not None:
            surface = replace(self.surface, mode_shapes=self.surface.mode_shapes[idx])
        return replace(
            self, frequency=self.frequency[idx], modal_mass=self.modal_mass[ix],
            modal_stiffness=self.modal_stiffness[ix], modal_damping=self.modal_damping[ix],
            L=self.L[idx], S=self.S[idx], G=self.G[idx], P=self.P[ix], H=self.H[ix], surface=surface)

    with_modes = select_modes

    def translated(self, d) -> "FlexModel":
        """The same spacecraft about the new origin O' = O + d (d (3,) m in body axes)."""
        d = np.asarray(d, dtype=float)
        M, c0 = self.mass, self.first_moment
        one = np.eye(3)
        J = (self.inertia - 2.0 * (d @ c0) * one + M * (d @ d) * one
             + np.outer(c0, d) + np.outer(d, c0) - M * np.outer(d, d))
        S = self.S - np.cross(d, self.L)
        dL = self.L @ d
        G = (self.G - 2.0 * dL[:, None, None] * one + self.L[:, :, None] * d[None, None, :]
             + d[None, :, None] * self.L[:, None, :])
        wheels = replace(self.wheels, position=self.wheels.position - d)
        surface = None if self.surface is None else replace(self.surface, points=self.surface.points - d)
        return replace(self, first_moment=c0 - M * d, inertia=J, S=S, G=G, wheels=wheels,
                       surface=surface, origin=self.origin + self.axes.T @ d)

    def rotated(self, R) -> "FlexModel":
        """The same spacecraft in new body axes: components r' = R r (R (3,3) proper rotation)."""
        R = np.asarray(R, dtype=float)
        bad = rotation_defect(R)
        if bad:
            raise ModelError(f"rotated: R: {bad}")
        t = lambda X: np.einsum("ab,...bc,dc->...ad", R, X, R)  # noqa: E731  R X R^T
        w = self.wheels
        wheels = replace(w, position=w.position @ R.T, gimbal_axis=w.gimbal_axis @ R.T,
                         spin_axis=w.spin_axis @ R.T)
        surface = None
        if self.surface is not None:
            surface = replace(self.surface, points=self.surface.points @ R.T,
                              mode_shapes=self.surface.mode_shapes @ R.T)
        return replace(self, first_moment=R @ self.first_moment, inertia=t(self.inertia),
                       L=self.L @ R.T, S=self.S @ R.T, G=t(self.G), P=self.P @ R.T, H=t(self.H),
                       axes=R @ self.axes, wheels=wheels, surface=surface)

    def scaled_modes(self, a) -> "FlexModel":
        """Mode i multiplied by a[i] (N,): eps_i is then divided by it."""
        a = np.asarray(a, dtype=float).reshape(-1)
        aa = np.outer(a, a)
        surface = None
        if self.surface is not None:
            surface = replace(self.surface, mode_shapes=self.surface.mode_shapes * a[:, None, None])
        return replace(self, modal_mass=self.modal_mass * aa, modal_stiffness=self.modal_stiffness * aa,
                       modal_damping=self.modal_damping * aa, L=self.L * a[:, None],
                       S=self.S * a[:, None], G=self.G * a[:, None, None],
                       P=self.P * aa[:, :, None], H=self.H * aa[:, :, None, None], surface=surface)

    def _wheel_point_masses(self, wheels: WheelCluster, sign: float):
        """M, c0, J with ``sign`` times the wheels' point masses added."""
        M, c0, J = self.mass, self.first_moment.copy(), self.inertia.copy()
        for m, w in zip(wheels.mass, wheels.position):
            M += sign * m
            c0 += sign * m * w
            J += sign * m * (w @ w * np.eye(3) - np.outer(w, w))
        return M, c0, J

    def with_wheels(self, wheels: WheelCluster, add_point_masses: bool = True) -> "FlexModel":
        """This structure with ``wheels`` mounted; with ``add_point_masses`` their
        masses are added to M, c0 and J as points at their positions (the format's
        convention), as needed when the structure's mass did not contain them."""
        if not add_point_masses:
            return replace(self, wheels=wheels)
        M, c0, J = self._wheel_point_masses(wheels, +1.0)
        return replace(self, mass=M, first_moment=c0, inertia=J, wheels=wheels)

    def without_wheels(self) -> "FlexModel":
        """The structure with its wheels and their point masses taken off."""
        M, c0, J = self._wheel_point_masses(self.wheels, -1.0)
        return replace(self, mass=M, first_moment=c0, inertia=J, wheels=WheelCluster.empty())

    def save(self, path) -> None:
        """Write this model to ``path`` (format fe2flex-model v1, atomically)."""
        from .h5.write import write_model  # the file layer, loaded only when saving
        write_model(self, path)

    @classmethod
    def rigid(cls, mass: float, inertia, first_moment=(0.0, 0.0, 0.0), **kw) -> "FlexModel":
        """A spacecraft with no flexible modes (N = 0)."""
        z = np.zeros
        return cls(mass=mass, first_moment=first_moment, inertia=inertia, frequency=z(0),
                   modal_mass=z((0, 0)), modal_stiffness=z((0, 0)), modal_damping=z((0, 0)),
                   L=z((0, 3)), S=z((0, 3)), G=z((0, 3, 3)), P=z((0, 0, 3)), H=z((0, 0, 3, 3)), **kw)

