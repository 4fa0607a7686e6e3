"""The state rate from the accelerations, compiled: the kinematics of
kinematics.py (its own functions, compiled here) and the power of docs/theory.md
§6.2 into the work slot, in the layout of layout.py. Kernels (jit.py)."""
from __future__ import annotations

from ..kinematics import quaternion_rate_into, rotation_into
from ..layout import EPS, OMEGA, POSITION, QUATERNION, VELOCITY
from ..solution import ACC_A, ACC_EPS, ACC_OMEGADOT, NONE
from .jit import accel_starts, inputs_starts, kernel, state_starts

rotation = kernel(rotation_into)
quaternion_rate = kernel(quaternion_rate_into)


@kernel(inline="always")
def power(y, u, m, acc, A):
    """dE/dt = f.v + g.omega + Q.epsdot - epsdot^T c epsdot + sum_j (G_j gammadot_j
    + S_j Omega_j) (docs/theory.md §6.2), v = A^T V the body velocity of O (zero
    without translation), A the rotation matrix at y."""
    N, K = m.N, m.K
    _, o_g, o_gd, o_O, _, _ = state_starts(m.Nf, K)
    _, _, o_G, o_S, _ = accel_starts(N, K)
    _, _, i_f, i_g, i_Q, _ = inputs_starts(K, m.Nf)
    ed = y[EPS + m.Nf:EPS + m.Nf + N]
    p = 0.0
    for j in range(K):
        p += acc[o_G + j] * y[o_gd + j] + acc[o_S + j] * y[o_O + j]
    if m.translation:
        for a in range(3):
            p += u[i_f + a] * (A[0, a] * y[VELOCITY] + A[1, a] * y[VELOCITY + 1] + A[2, a] * y[VELOCITY + 2])
    for a in range(3):
        p += u[i_g + a] * y[OMEGA + a]
    for k in range(N):
        p += u[i_Q + k] * ed[k]
    if m.kc_diagonal:
        for k in range(N):
            p -= m.c_d[k] * ed[k] * ed[k]
    else:
        for k in range(N):
            for i in range(N):
                p -= ed[k] * m.c[k, i] * ed[i]
    return p


@kernel(inline="always")
def state_rate(y, u, m, acc, A, ydot):
    """ydot = dy/dt from the accelerations acc; A (3,3) scratch for the rotation
    matrix. Parts a hypothesis freezes (position and velocity without translation,
    eps without modes, dropped gimbal and spin axes) have zero rate."""
    N, K = m.N, m.K
    o_ed, o_g, o_gd, o_O, o_W, _ = state_starts(m.Nf, K)
    o_gdd, o_Odd, _, _, _ = accel_starts(N, K)
    for i in range(ydot.shape[0]):
        ydot[i] = 0.0
    rotation(y[QUATERNION:QUATERNION + 4], A)
    if m.translation:
        for a in range(3):
            ydot[POSITION + a] = y[VELOCITY + a]
            ydot[VELOCITY + a] = A[a, 0] * acc[ACC_A] + A[a, 1] * acc[ACC_A + 1] + A[a, 2] * acc[ACC_A + 2]
    quaternion_rate(y[QUATERNION:QUATERNION + 4], y[OMEGA:OMEGA + 3], ydot[QUATERNION:QUATERNION + 4])
    for a in range(3):
        ydot[OMEGA + a] = acc[ACC_OMEGADOT + a]
    for k in range(N):
        ydot[EPS + k] = y[o_ed + k]
        ydot[o_ed + k] = acc[ACC_EPS + k]
    for j in range(K):
        ydot[o_g + j] = y[o_gd + j] if m.gmode[j] != NONE else 0.0
        ydot[o_gd + j] = acc[o_gdd + j]
        ydot[o_O + j] = acc[o_Odd + j]
    ydot[o_W] = power(y, u, m, acc, A)
