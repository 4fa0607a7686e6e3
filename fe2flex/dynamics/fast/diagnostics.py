"""Energy, momenta and motor torques at one state, compiled (docs/theory.md §6),
from the terms the right-hand side assembles (terms.inertia_terms) instead of
the full mass matrix that Dynamics.energy and Dynamics.momentum (the numpy
reference) build.

With u = (v, omega, epsdot, gammadot, Omega) over the degrees of freedom and the
mass matrix of docs/theory.md §5.1, its rows times u are
  p  = M v + omega x c + L epsdot                                  (linear momentum, body)
  h  = c x v + J_T omega + S~ epsdot + sum_j (Yg_j gammadot_j g_j + Iws_j Omega_j s_j)
  mu = L^T v + S~^T omega + m epsdot                               (modal momenta)
  Yg_j (g_j.omega + gammadot_j),  Iws_j (s_j.omega + Omega_j)      (wheel momenta)
and T = 1/2 u.(those rows); v = 0 without translation, and an axis the
hypothesis drops (NONE) is not a degree of freedom. Kernels (jit.py).
"""
from __future__ import annotations

from ..layout import EPS, OMEGA, POSITION, QUATERNION, VELOCITY
from ..solution import ACCEL, NONE, TORQUE
from .jit import accel_starts, kernel, state_starts
from .rate import rotation
from .solve import explicit_solve
from .terms import force_terms, inertia_terms, modal_sums

#: the row that sample_diagnostics fills: T, V (J), P (3, N s, inertial), H (3,
#: N m s, inertial, about the inertial origin; about O without translation), then
#: the gimbal and the spin motor torques (K each, N m)
DIAG_T, DIAG_V, DIAG_P, DIAG_H, DIAG_TORQUES = 0, 1, 2, 5, 8


def diagnostics_size(K: int) -> int:
    """Length of sample_diagnostics' row for K wheels."""
    return DIAG_TORQUES + 2 * K


@kernel(inline="always")
def energy_momentum(y, m, w, A, out):
    """out[DIAG_T..DIAG_H+3] = T, V, P, H at y (module docstring), with w holding
    inertia_terms at y and A the rotation matrix at y."""
    N, K = m.N, m.K
    o_ed, o_g, o_gd, o_O, _, _ = state_starts(m.Nf, K)
    om = y[OMEGA:OMEGA + 3]
    ed = y[o_ed:o_ed + N]
    eps = y[EPS:EPS + N]
    v0, v1, v2 = 0.0, 0.0, 0.0
    if m.translation:                       # v = A^T V
        V = y[VELOCITY:VELOCITY + 3]
        v0 = A[0, 0] * V[0] + A[1, 0] * V[1] + A[2, 0] * V[2]
        v1 = A[0, 1] * V[0] + A[1, 1] * V[1] + A[2, 1] * V[2]
        v2 = A[0, 2] * V[0] + A[1, 2] * V[1] + A[2, 2] * V[2]
    c = w.c
    # p = M v + omega x c + L epsdot;  h = c x v + J_T omega + S~ epsdot + wheels
    p0 = m.M * v0 + om[1] * c[2] - om[2] * c[1]
    p1 = m.M * v1 + om[2] * c[0] - om[0] * c[2]
    p2 = m.M * v2 + om[0] * c[1] - om[1] * c[0]
    h0 = c[1] * v2 - c[2] * v1
    h1 = c[2] * v0 - c[0] * v2
    h2 = c[0] * v1 - c[1] * v0
    for a in range(3):
        x = w.JT[a, 0] * om[0] + w.JT[a, 1] * om[1] + w.JT[a, 2] * om[2]
        if a == 0:
            h0 += x
        elif a == 1:
            h1 += x
        else:
            h2 += x
    twoT = 0.0
    for k in range(N):
        e = ed[k]
        p0 += m.L[k, 0] * e
        p1 += m.L[k, 1] * e
        p2 += m.L[k, 2] * e
        h0 += w.St[0, k] * e
        h1 += w.St[1, k] * e
        h2 += w.St[2, k] * e
        mu = m.L[k, 0] * v0 + m.L[k, 1] * v1 + m.L[k, 2] * v2 \
            + w.St[0, k] * om[0] + w.St[1, k] * om[1] + w.St[2, k] * om[2]
        if m.m_diagonal:
            mu += m.m[k, k] * e
        else:
            for i in range(N):
                mu += m.m[k, i] * ed[i]
        twoT += e * mu
    for j in range(K):
        for axis, rate, inertia, mode in ((m.g[j], y[o_gd + j], m.Yg[j], m.gmode[j]),
                                          (w.s[j], y[o_O + j], m.Iws[j], m.smode[j])):
            if mode != NONE:          # inertia rate (axis . omega + rate): the axis's momentum row
                x = inertia * rate
                h0 += x * axis[0]
                h1 += x * axis[1]
                h2 += x * axis[2]
                twoT += x * (axis[0] * om[0] + axis[1] * om[1] + axis[2] * om[2] + rate)
    twoT += v0 * p0 + v1 * p1 + v2 * p2 + om[0] * h0 + om[1] * h1 + om[2] * h2
    Vel = 0.0
    if m.kc_diagonal:
        for k in range(N):
            Vel += m.k_d[k] * eps[k] * eps[k]
    else:
        for k in range(N):
            for i in range(N):
                Vel += eps[k] * m.k[k, i] * eps[i]
    out[DIAG_T] = 0.5 * twoT
    out[DIAG_V] = 0.5 * Vel
    for a in range(3):
        P = A[a, 0] * p0 + A[a, 1] * p1 + A[a, 2] * p2
        out[DIAG_P + a] = P
        out[DIAG_H + a] = A[a, 0] * h0 + A[a, 1] * h1 + A[a, 2] * h2
    if m.translation:                       # H about the inertial origin: + R x P
        R = y[POSITION:POSITION + 3]
        P0, P1, P2 = out[DIAG_P], out[DIAG_P + 1], out[DIAG_P + 2]
        out[DIAG_H] += R[1] * P2 - R[2] * P1
        out[DIAG_H + 1] += R[2] * P0 - R[0] * P2
        out[DIAG_H + 2] += R[0] * P1 - R[1] * P0


@kernel(inline="always")
def state_energy_momentum(y, m, w, rates, out):
    """out[DIAG_T..DIAG_H+3] = T, V, P, H at y: modal_sums (their rate sums too when
    ``rates``), inertia_terms and A(q) into w.R, then energy_momentum."""
    N = m.N
    modal_sums(m, y[EPS:EPS + N], y[EPS + m.Nf:EPS + m.Nf + N], w, rates)
    inertia_terms(y, m, w)
    rotation(y[QUATERNION:QUATERNION + 4], w.R)
    energy_momentum(y, m, w, w.R, out)


@kernel(inline="always")
def recovers_torques(m) -> bool:
    """Whether a motor torque must be recovered from the accelerations (some axis
    has a prescribed acceleration); otherwise every torque is an input or zero."""
    for j in range(m.K):
        if m.gmode[j] == ACCEL or m.smode[j] == ACCEL:
            return True
    return False


@kernel
def sample_diagnostics(y, u, m, w, acc, out):
    """out (diagnostics_size(K),) = T, V, P, H and the motor torques at the state y
    with inputs u: one assembly of the inertia terms, and the explicit solve
    (docs/theory.md §4) only when a torque must be recovered. acc: scratch of
    acc_starts' size."""
    N, K = m.N, m.K
    solve = recovers_torques(m)
    state_energy_momentum(y, m, w, solve, out)
    if solve:
        force_terms(y, u, m, w)
        explicit_solve(m, w, u, acc)
        _, _, o_G, o_S, _ = accel_starts(N, K)
        for j in range(K):
            out[DIAG_TORQUES + j] = acc[o_G + j]
            out[DIAG_TORQUES + K + j] = acc[o_S + j]
    else:
        for j in range(K):
            out[DIAG_TORQUES + j] = u[j] if m.gmode[j] == TORQUE else 0.0
            out[DIAG_TORQUES + K + j] = u[K + j] if m.smode[j] == TORQUE else 0.0
