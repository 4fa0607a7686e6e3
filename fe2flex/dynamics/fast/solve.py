"""The accelerations from the terms, compiled: the explicit solution of docs/theory.md
§4 (as explicit.solve_explicit) and the reference route of §5 (the
full mass matrix by a dense LU, as coupled.solve_coupled).

Both fill the flat acceleration vector acc (solution.acc_starts): a (3),
omegadot (3), epsddot (N), gammaddot, Omegadot, gimbal_torque, spin_torque (K each).
The explicit solve is a kernel (jit.py: no allocation); the coupled one allocates
its matrix and LAPACK's LU copies it.
"""
from __future__ import annotations

import numpy as np

from ..solution import ACC_A, ACC_EPS, ACC_OMEGADOT, ACCEL, TORQUE
from .jit import accel_starts, allocating, kernel
from .linalg import inv3, mmt3_into, mv3_into


@kernel
def _fold_axis(mode, value, bias, inertia, axis, Psi, JT):
    """One wheel axis into Psi and J_T (docs/theory.md §4.3): torque-driven, its
    starred acceleration (value + bias) / inertia moves inertia axis axis^T to the
    left; prescribed, inertia * value * axis goes to the right; NONE: nothing."""
    if mode == TORQUE:
        r = value + bias
        for a in range(3):
            Psi[a] -= r * axis[a]
            for b in range(3):
                JT[a, b] -= inertia * axis[a] * axis[b]
    elif mode == ACCEL:
        for a in range(3):
            Psi[a] -= inertia * value * axis[a]


@kernel
def _axis(mode, value, bias, inertia, along):
    """(acceleration, motor torque) of one wheel axis from its equation
    inertia (along + acceleration) = torque + bias, along = axis . omegadot."""
    if mode == TORQUE:
        return (value + bias) / inertia - along, value
    if mode == ACCEL:
        return value, inertia * (along + value) - bias
    return 0.0, 0.0


@kernel(inline="always")
def wheel_accelerations(m, w, u, wd, acc):
    """Wheel accelerations and motor torques into acc once omegadot = wd is known
    (the wheel equations of docs/theory.md §3.5); an axis the hypothesis drops
    (NONE) has neither."""
    K = m.K
    o_gdd, o_Odd, o_G, o_S, _ = accel_starts(m.N, K)
    for j in range(K):
        gw = m.g[j, 0] * wd[0] + m.g[j, 1] * wd[1] + m.g[j, 2] * wd[2]
        sw = w.s[j, 0] * wd[0] + w.s[j, 1] * wd[1] + w.s[j, 2] * wd[2]
        gdd, Gt = _axis(m.gmode[j], u[j], w.bg[j], m.Yg[j], gw)
        Odd, Stq = _axis(m.smode[j], u[K + j], w.bs[j], m.Iws[j], sw)
        acc[o_gdd + j] = gdd
        acc[o_Odd + j] = Odd
        acc[o_G + j] = Gt
        acc[o_S + j] = Stq


@kernel(inline="always")
def explicit_solve(m, w, u, acc):
    """docs/theory.md §4 from the terms in w (evaluate_terms): fills acc.
    w.JT and w.Psi are overwritten (torque-driven axes folded in); scratch:
    w.mat, w.vec (the names below)."""
    N, K = m.N, m.K
    # the fields as locals: a field read inside a loop costs a reference count each time
    St, XS, XT, Theta, Psi, JT, Phi, cc = w.St, w.XS, w.XT, w.Theta, w.Psi, w.JT, w.Phi, w.c
    minv_d, minv, L, XL, A0 = m.minv_d, m.minv, m.L, m.XL, m.A0
    gmode, smode, bg, bs, Yg, Iws, gax, s = m.gmode, m.smode, w.bg, w.bs, m.Yg, m.Iws, m.g, w.s
    D, Di, B, DiC, Sm, Si = w.mat[0], w.mat[1], w.mat[2], w.mat[3], w.mat[4], w.mat[5]
    r1, r2, av, wd, Dir2, x = w.vec[0], w.vec[1], w.vec[2], w.vec[3], w.vec[4], w.vec[5]
    for j in range(K):
        _fold_axis(gmode[j], u[j], bg[j], Yg[j], gax[j], Psi, JT)
        _fold_axis(smode[j], u[K + j], bs[j], Iws[j], s[j], Psi, JT)
    # m^-1 S~^T and m^-1 Theta (m^-1 L^T = XL is constant)
    if m.m_diagonal:
        for k in range(N):
            for a in range(3):
                XS[k, a] = St[a, k] * minv_d[k]
            XT[k] = Theta[k] * minv_d[k]
    else:
        for k in range(N):
            x0, x1, x2, x3 = 0.0, 0.0, 0.0, 0.0
            for i in range(N):
                mk = minv[k, i]
                x0 += mk * St[0, i]
                x1 += mk * St[1, i]
                x2 += mk * St[2, i]
                x3 += mk * Theta[i]
            XS[k, 0], XS[k, 1], XS[k, 2], XT[k] = x0, x1, x2, x3
    # D = J' - S~ m^-1 S~^T, r2 = Psi - S~ m^-1 Theta
    for a in range(3):
        r2[a] = Psi[a]
        for k in range(N):
            r2[a] -= St[a, k] * XT[k]
        for b in range(3):
            v = JT[a, b]
            for k in range(N):
                v -= St[a, k] * XS[k, b]
            D[a, b] = v
    inv3(D, Di)
    mv3_into(Di, r2, Dir2)
    if m.translation:
        # B = -c^ - L m^-1 S~^T, C = B^T, r1 = Phi - L m^-1 Theta; Schur complement in a
        for a in range(3):
            r1[a] = Phi[a]
            for k in range(N):
                r1[a] -= L[k, a] * XT[k]
            for b in range(3):
                v = 0.0
                for k in range(N):
                    v -= L[k, a] * XS[k, b]
                B[a, b] = v
        B[0, 1] += cc[2]
        B[0, 2] -= cc[1]
        B[1, 0] -= cc[2]
        B[1, 2] += cc[0]
        B[2, 0] += cc[1]
        B[2, 1] -= cc[0]
        mmt3_into(Di, B, DiC)                       # Di C = Di B^T
        for a in range(3):                          # Sm = A0 - B Di C
            for b in range(3):
                Sm[a, b] = A0[a, b] - (B[a, 0] * DiC[0, b] + B[a, 1] * DiC[1, b] + B[a, 2] * DiC[2, b])
        inv3(Sm, Si)
        mv3_into(B, Dir2, x)                        # av = Sm^-1 (r1 - B Di r2)
        for a in range(3):
            x[a] = r1[a] - x[a]
        mv3_into(Si, x, av)
        mv3_into(DiC, av, x)                        # wd = Di r2 - Di C av
        for a in range(3):
            wd[a] = Dir2[a] - x[a]
    else:
        for a in range(3):
            av[a] = 0.0
            wd[a] = Dir2[a]
    for a in range(3):
        acc[ACC_A + a] = av[a]
        acc[ACC_OMEGADOT + a] = wd[a]
    for k in range(N):
        acc[ACC_EPS + k] = XT[k] - (XL[k, 0] * av[0] + XL[k, 1] * av[1] + XL[k, 2] * av[2]) \
            - (XS[k, 0] * wd[0] + XS[k, 1] * wd[1] + XS[k, 2] * wd[2])
    wheel_accelerations(m, w, u, wd, acc)


@kernel
def _wheel_dof(Mb, r, row, iw, axis, inertia, mode, value, bias):
    """One wheel axis in the coupled system: a torque-driven axis gets its row and
    column (inertia * axis against omega, inertia on the diagonal, value + bias on
    the right); a prescribed one moves inertia * axis * value to omega's right-hand
    side. Returns the next free row."""
    if mode == TORQUE:
        Mb[row, row] = inertia
        r[row] = value + bias
        for a in range(3):
            Mb[iw + a, row] = inertia * axis[a]
            Mb[row, iw + a] = inertia * axis[a]
        return row + 1
    if mode == ACCEL:
        for a in range(3):
            r[iw + a] -= inertia * axis[a] * value
    return row


@allocating
def coupled_solve(m, w, u, acc):
    """As explicit_solve, by the reference route of docs/theory.md §5: the mass
    matrix over the free unknowns (a, omegadot, epsddot, torque-driven gammaddot
    and Omegadot) assembled and solved by a dense LU; prescribed wheel
    accelerations moved to the right."""
    N, K = m.N, m.K
    na = 3 if m.translation else 0
    ng = 0
    ns = 0
    for j in range(K):
        if m.gmode[j] == TORQUE:
            ng += 1
        if m.smode[j] == TORQUE:
            ns += 1
    n = na + 3 + N + ng + ns
    Mb = np.zeros((n, n))
    r = np.zeros(n)
    iw = na
    ie = na + 3
    cc = w.c
    if m.translation:
        for a in range(3):
            Mb[a, a] = m.M
            r[a] = w.Phi[a]
            for k in range(N):
                Mb[a, ie + k] = m.L[k, a]
                Mb[ie + k, a] = m.L[k, a]
        # -c^ in the (a, omega) block, c^ in its transpose
        Mb[0, iw + 1], Mb[0, iw + 2], Mb[1, iw + 2] = cc[2], -cc[1], cc[0]
        Mb[1, iw + 0], Mb[2, iw + 0], Mb[2, iw + 1] = -cc[2], cc[1], -cc[0]
        for a in range(3):
            for b in range(3):
                Mb[iw + b, a] = Mb[a, iw + b]   # the matrix is symmetric
    for a in range(3):
        r[iw + a] = w.Psi[a]
        for b in range(3):
            Mb[iw + a, iw + b] = w.JT[a, b]
        for k in range(N):
            Mb[iw + a, ie + k] = w.St[a, k]
            Mb[ie + k, iw + a] = w.St[a, k]
    for k in range(N):
        r[ie + k] = w.Theta[k]
        for i in range(N):
            Mb[ie + k, ie + i] = m.m[k, i]
    row = ie + N
    for j in range(K):
        row = _wheel_dof(Mb, r, row, iw, m.g[j], m.Yg[j], m.gmode[j], u[j], w.bg[j])
    for j in range(K):
        row = _wheel_dof(Mb, r, row, iw, w.s[j], m.Iws[j], m.smode[j], u[K + j], w.bs[j])
    x = np.linalg.solve(Mb, r)
    for a in range(3):
        acc[ACC_A + a] = x[a] if m.translation else 0.0
        acc[ACC_OMEGADOT + a] = x[iw + a]
    for k in range(N):
        acc[ACC_EPS + k] = x[ie + k]
    wheel_accelerations(m, w, u, x[iw:iw + 3], acc)
