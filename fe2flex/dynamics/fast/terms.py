"""The terms of the equations of motion at one state (docs/theory.md §3),
compiled: what terms.state_terms computes in numpy, written as loops into a
Workspace so that one evaluation allocates nothing of size N.

Split by what needs them: ``inertia_terms`` (J_T with the wheels, S~, c: the mass
matrix blocks the energy and momenta are made of, docs/theory.md §6) and
``force_terms`` (Phi, Psi0, Theta and the wheel equations' bias terms, the
right-hand sides); the right-hand side needs both, the diagnostics only the first.
Kernels (jit.py): nothing here allocates, scratch is the Workspace's.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from ..layout import EPS, OMEGA
from ..solution import NONE
from .jit import allocating, kernel, state_starts
from .linalg import cross_into, set_symmetric

#: scratch and results of one evaluation (shapes for N kept modes, K wheels):
#: Pe, Pd (3,N) sum_j P_kj eps_j and sum_j P_kj epsdot_j; Y (6,N) sum_k (H_ik + H_ki)
#: eps_k packed; s, t (K,3) current spin and transverse axes; JT (3,3); Jd (3,3)
#: Jdot; St (3,N) S~; c (3,); Phi (3,), Psi (3,) (Psi0 of terms.py), Theta (N,);
#: bg, bs (K,); XS (N,3), XT (N,) m^-1 S~^T and m^-1 Theta (the explicit solve's);
#: R (3,3) the rotation matrix A(q); vec (8,3) and mat (6,3,3) scratch vectors and
#: matrices (each function that uses them says which rows are what).
Workspace = namedtuple("Workspace", ("Pe", "Pd", "Y", "s", "t", "JT", "Jd", "St", "c", "Phi", "Psi", "Theta",
                                     "bg", "bs", "XS", "XT", "R", "vec", "mat"))


@allocating
def workspace(m):
    """A fresh Workspace for the KernelModel m."""
    N, K = m.N, m.K
    return Workspace(np.zeros((3, N)), np.zeros((3, N)), np.zeros((6, N)), np.zeros((K, 3)), np.zeros((K, 3)),
                     np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, N)), np.zeros(3), np.zeros(3), np.zeros(3),
                     np.zeros(N), np.zeros(K), np.zeros(K), np.zeros((N, 3)), np.zeros(N), np.zeros((3, 3)),
                     np.zeros((8, 3)), np.zeros((6, 3, 3)))


@kernel(fastmath=True)
def modal_sums(m, eps, ed, w, rates):
    """w.Pe, w.Y and (when ``rates``) w.Pd: the O(N^2) part, written as contiguous
    dot products so that they vectorise. The reduced hypotheses have P = 0, and
    Y only in Singh's centrifugal term (zero otherwise)."""
    N = m.N
    P3, H6 = m.P3, m.H6             # locals: no reference counting inside the loops
    for d in range(3):
        for k in range(N):
            sa = 0.0
            sb = 0.0
            if not m.reduced:
                for j in range(N):
                    p = P3[d, k, j]
                    sa += p * eps[j]
                    sb += p * ed[j]
            w.Pe[d, k] = sa
            w.Pd[d, k] = sb if rates else 0.0
    keep_y = not m.reduced or m.centrifugal
    for c in range(6):
        for i in range(N):
            sy = 0.0
            if keep_y:
                for k in range(N):
                    sy += H6[c, i, k] * eps[k]
            w.Y[c, i] = sy


@kernel(inline="always")
def inertia_terms(y, m, w):
    """w.s, w.t (the gimbal-turned axes, docs/theory.md §1.3), w.JT = J_T with the
    wheels' I_j(gamma), w.St = S~ and w.c at the state y; w.Pe and w.Y must hold
    modal_sums. The reduced hypotheses (eqs. 9-11) keep J + sum_j I_j(gamma_j),
    S and c0."""
    N, K = m.N, m.K
    o_g = state_starts(m.Nf, K)[1]
    eps = y[EPS:EPS + N]
    G6, Y, JT, s, t, s0, t0, g = m.G6, w.Y, w.JT, w.s, w.t, m.s0, m.t0, m.g
    Yg, Ys, Yt, S, L, St, Pe, c = m.Yg, m.Ys, m.Yt, m.S, m.L, w.St, w.Pe, w.c
    reduced = m.reduced
    # J_T = J + sum_i G_i eps_i + 1/2 sum_i Y_i eps_i
    for k6 in range(6):
        a_ = 0.0
        if not reduced:
            for i in range(N):
                a_ += (G6[k6, i] + 0.5 * Y[k6, i]) * eps[i]
        set_symmetric(JT, k6, a_)
    for j in range(K):
        cg, sg = np.cos(y[o_g + j]), np.sin(y[o_g + j])
        for a in range(3):
            s[j, a] = cg * s0[j, a] + sg * t0[j, a]
            t[j, a] = -sg * s0[j, a] + cg * t0[j, a]
    for a in range(3):
        for b in range(3):
            v = m.J[a, b]
            for j in range(K):
                v += Yg[j] * g[j, a] * g[j, b] + Ys[j] * s[j, a] * s[j, b] + Yt[j] * t[j, a] * t[j, b]
            JT[a, b] += v
    for a in range(3):
        c[a] = m.c0[a]
        for k in range(N):
            St[a, k] = S[k, a] - (0.0 if reduced else Pe[a, k])
            if not reduced:
                c[a] += L[k, a] * eps[k]


@kernel(inline="always")
def _theta(y, u, m, w, G_weight):
    """w.Theta = Q - c epsdot - k eps + 2 (P epsdot)^T omega
    + 1/2 omega.(G_weight G_k + Y_k) omega (the P term is zero in w.Pd when dropped)."""
    N, K = m.N, m.K
    eps = y[EPS:EPS + N]
    ed = y[EPS + m.Nf:EPS + m.Nf + N]
    Q = u[2 * K + 6:2 * K + 6 + N]
    om = y[OMEGA:OMEGA + 3]
    w00, w11, w22 = om[0] * om[0], om[1] * om[1], om[2] * om[2]
    w01, w02, w12 = 2 * om[0] * om[1], 2 * om[0] * om[2], 2 * om[1] * om[2]
    for k in range(N):
        th = Q[k] + 2.0 * (w.Pd[0, k] * om[0] + w.Pd[1, k] * om[1] + w.Pd[2, k] * om[2]) + 0.5 * (
            (G_weight * m.G6[0, k] + w.Y[0, k]) * w00 + (G_weight * m.G6[1, k] + w.Y[1, k]) * w11
            + (G_weight * m.G6[2, k] + w.Y[2, k]) * w22 + (G_weight * m.G6[3, k] + w.Y[3, k]) * w01
            + (G_weight * m.G6[4, k] + w.Y[4, k]) * w02 + (G_weight * m.G6[5, k] + w.Y[5, k]) * w12)
        if m.kc_diagonal:
            th -= m.c_d[k] * ed[k] + m.k_d[k] * eps[k]
        w.Theta[k] = th
    if not m.kc_diagonal:
        for k in range(N):
            acc_ = 0.0
            for i in range(N):
                acc_ += m.c[k, i] * ed[i] + m.k[k, i] * eps[i]
            w.Theta[k] -= acc_


@kernel(inline="always")
def force_terms(y, u, m, w):
    """w.Phi, w.Psi (Psi0: Psi without its gammaddot and Omegadot terms), w.Theta,
    w.bg, w.bs (and w.Jd) at the state y with inputs u (fe2flex.dynamics.inputs.
    input_starts), after inertia_terms (docs/theory.md §3.4; the reduced
    hypotheses as hypotheses.py says). Scratch: w.vec's rows 0-5."""
    N, K = m.N, m.K
    _, o_g, o_gd, o_O, _, _ = state_starts(m.Nf, K)
    f = u[2 * K:2 * K + 3]
    g = u[2 * K + 3:2 * K + 6]
    om = y[OMEGA:OMEGA + 3]
    ed = y[EPS + m.Nf:EPS + m.Nf + N]
    v1, v2, v3, gyro, Le, Sted = w.vec[0], w.vec[1], w.vec[2], w.vec[3], w.vec[4], w.vec[5]
    if m.reduced:
        # eqs. 9-11: Psi0 = g (- omega x sum_j Iws Omega_j s_j with Di Gennaro's spins), no
        # Phi, no wheel bias terms; Theta without G and P (Singh keeps its Y term)
        for a in range(3):
            v1[a] = 0.0
            w.Phi[a] = 0.0
        for j in range(K):
            w.bg[j] = 0.0
            w.bs[j] = 0.0
            if m.smode[j] != NONE:
                for a in range(3):
                    v1[a] += m.Iws[j] * y[o_O + j] * w.s[j, a]
        cross_into(om, v1, v2)
        for a in range(3):
            w.Psi[a] = g[a] - v2[a]
        _theta(y, u, m, w, 0.0)
        return

    # Jdot = sum_i (G_i + Y_i) epsdot_i
    Jd = w.Jd
    for c in range(6):
        b_ = 0.0
        for i in range(N):
            b_ += (m.G6[c, i] + w.Y[c, i]) * ed[i]
        set_symmetric(Jd, c, b_)
    # wheels: gyroscopic terms and the wheel equations' bias terms
    for a in range(3):
        gyro[a] = 0.0
        v1[a] = 0.0                          # h_w, the wheels' relative momentum
    s, t, Ys, Yt, Yg, Iws, gax, bg, bs = w.s, w.t, m.Ys, m.Yt, m.Yg, m.Iws, m.g, w.bg, w.bs
    for j in range(K):
        ws = s[j, 0] * om[0] + s[j, 1] * om[1] + s[j, 2] * om[2]
        wt = t[j, 0] * om[0] + t[j, 1] * om[1] + t[j, 2] * om[2]
        gd = y[o_gd + j]
        Om = y[o_O + j]
        dY = Ys[j] - Yt[j]
        for a in range(3):
            gyro[a] += (Iws[j] * Om * gd + dY * gd * ws) * t[j, a] + dY * gd * wt * s[j, a]
            v1[a] += Yg[j] * gd * gax[j, a] + Iws[j] * Om * s[j, a]
        bg[j] = dY * ws * wt + Iws[j] * Om * wt
        bs[j] = -Iws[j] * gd * wt
    cross_into(om, v1, v2)
    for a in range(3):
        gyro[a] += v2[a]
    # c, L epsdot, S~ epsdot
    for a in range(3):
        Le[a] = 0.0
        Sted[a] = 0.0
        for k in range(N):
            Le[a] += m.L[k, a] * ed[k]
            Sted[a] += w.St[a, k] * ed[k]
    # Phi = f - w x (w x c) - 2 w x (L epsdot)
    cross_into(om, w.c, v1)
    cross_into(om, v1, v2)
    cross_into(om, Le, v3)
    for a in range(3):
        w.Phi[a] = (f[a] - v2[a] - 2.0 * v3[a]) if m.translation else 0.0
    # Psi0 = g - w x (J_T w) - w x (S~ epsdot) - Jdot w - gyro
    for a in range(3):
        v1[a] = w.JT[a, 0] * om[0] + w.JT[a, 1] * om[1] + w.JT[a, 2] * om[2] + Sted[a]
    cross_into(om, v1, v2)
    for a in range(3):
        w.Psi[a] = g[a] - v2[a] - (Jd[a, 0] * om[0] + Jd[a, 1] * om[1] + Jd[a, 2] * om[2]) - gyro[a]
    _theta(y, u, m, w, 1.0)


@kernel(inline="always")
def evaluate_terms(y, u, m, w):
    """Every term of docs/theory.md §3 at (y, u) into w."""
    N = m.N
    modal_sums(m, y[EPS:EPS + N], y[EPS + m.Nf:EPS + m.Nf + N], w, True)
    inertia_terms(y, m, w)
    force_terms(y, u, m, w)
