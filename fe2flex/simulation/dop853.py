"""DOP853's pieces in numba around the compiled right-hand side; the loop that
steps with them is step_loop.py (one loop for this scheme and the stiff one).

The method is DOP853 as scipy.integrate implements it (Hairer, Norsett & Wanner,
Solving ODEs I, section II.10; scipy's rk.py): the same coefficients (imported
from scipy, so they cannot drift), the same 5th/3rd-order blended error estimate,
RMS norm, initial step (common.select_initial_step, in step_loop.py),
step-size factors (safety 0.9, within 0.2..10, no growth right after a
rejection), minimum step, 7th-order interpolant and its evaluation order.

Here: the tableau and the factors, the state, control and limits arrays the loop
keeps its whole state in (so that a call picks up where the last stopped), one
evaluation of the right-hand side with the scenario's inputs (``rhs``), the
error norm and the interpolant, and the physical bounds a run is stopped at.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop

from ..dynamics.fast import coupled_kernel, explicit_kernel
from ..dynamics.fast.diagnostics import DIAG_T, DIAG_V, state_energy_momentum
from ..dynamics.fast.jit import allocating, kernel, state_starts
from ..dynamics.layout import EPS, OMEGA
from .compiled_inputs import input_vector

#: the Butcher tableau, error weights and interpolant of DOP853 (scipy's copy of
#: Hairer's dop853.f constants)
N_STAGES = _dop.N_STAGES                    # 12
A = np.ascontiguousarray(_dop.A, dtype=float)   # (16, 16), rows 13-15: dense-output stages
B = np.ascontiguousarray(_dop.B, dtype=float)   # (12,)
C = np.ascontiguousarray(_dop.C, dtype=float)   # (16,)
E3 = np.ascontiguousarray(_dop.E3, dtype=float)  # (13,)
E5 = np.ascontiguousarray(_dop.E5, dtype=float)  # (13,)
D = np.ascontiguousarray(_dop.D, dtype=float)   # (4, 16)
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
#: the smallest rtol solve_ivp accepts (it raises smaller ones to this)
RTOL_FLOOR = 100 * np.finfo(float).eps
ERROR_EXPONENT = -1.0 / 8.0                 # -1 / (error estimator order 7 + 1)

#: what step_loop.advance returns
DONE, SLICE, STEP_TOO_SMALL, NOT_FINITE, MAX_STEPS, BOUND = range(6)

#: fields of the state array st (float64): time s; the step size to try next s;
#: the proposal to carry over a breakpoint s; the previous accepted error;
#: evaluations, accepted and rejected steps; the segment; whether it has started;
#: the next output sample; E0 J; the largest energy scale so far J; which bound
#: was crossed (index into the limits) and the value that crossed it
(ST_T, ST_H, ST_HCARRY, ST_ERROLD, ST_NFEV, ST_NACC, ST_NREJ, ST_SEG, ST_STARTED, ST_KOUT, ST_E0, ST_ESCALE,
 ST_WHICH, ST_VALUE) = range(14)
ST_SIZE = 14

#: fields of the control array: rtol, atol, beta, carry (0/1), max_steps (attempted
#: steps), t_final (the scenario's end: no input clamp there, as solve_ivp)
CT_RTOL, CT_ATOL, CT_BETA, CT_CARRY, CT_MAX_STEPS, CT_T_FINAL = range(6)
CT_SIZE = 6

#: fields of the limits array: |omega| rad/s; eps^T m eps (kg m^2); the energy
#: bound, a fraction of the energy scale (0: off); then per wheel the gimbal rate
#: limit (K) and the spin limit (K), rad/s (inf: none)
LIM_OMEGA, LIM_MODAL, LIM_ENERGY, LIM_WHEELS = range(4)

#: the ``coupled`` argument of the functions below: which kernel, told by its type
#: so that numba compiles only the one a run uses (a None-typed argument makes
#: ``coupled is EXPLICIT`` a constant it prunes the other branch on; a bool
#: value would compile both kernels into every loop: the coupled one, with
#: LAPACK's LU, was a third of the first run's compile time)
EXPLICIT, COUPLED = None, True


def formulation_flag(formulation: str):
    """EXPLICIT or COUPLED for a Dynamics' formulation ("explicit" or "coupled")."""
    return COUPLED if formulation == "coupled" else EXPLICIT


#: the buffers of one integration (n = state size)
Buffers = namedtuple("Buffers", ("y", "K", "F", "y_new", "ytmp", "scale", "u", "acc", "diag"))


@allocating
def buffers(y0, nu, nacc):
    """Buffers for an integration from y0 (copied) with nu inputs, nacc accelerations."""
    n = y0.shape[0]
    return Buffers(y0.copy(), np.zeros((N_STAGES + 4, n)), np.zeros((7, n)), np.zeros(n), np.zeros(n),
                   np.zeros(n), np.zeros(nu), np.zeros(nacc), np.zeros(8))


# -- one evaluation ------------------------------------------------------------
@kernel(error_model="numpy")
def rhs(t, y, t_clamp, coupled, m, w, enc, hold, u, acc, out):
    """out = dy/dt at (t, y), the profiles evaluated at min(t, t_clamp), plus hold."""
    kind, start, count, params, prof, slot, weight = enc
    input_vector(t if t < t_clamp else t_clamp, kind, start, count, params, prof, slot, weight, u)
    for i in range(u.shape[0]):
        u[i] += hold[i]
    if coupled is EXPLICIT:
        explicit_kernel(y, u, m, w, out, acc)
    else:
        coupled_kernel(y, u, m, w, out, acc)


@kernel(error_model="numpy")
def rms(x, scale):
    s = 0.0
    for i in range(x.shape[0]):
        r = x[i] / scale[i]
        s += r * r
    return math.sqrt(s) / math.sqrt(x.shape[0])


@kernel(error_model="numpy")
def embedded_errors(K, i):
    """Component i of the 5th- and 3rd-order error estimates over h (sum_j E5[j]
    K[j], sum_j E3[j] K[j]; the step's h multiplies them in the norm)."""
    e5 = 0.0
    e3 = 0.0
    for j in range(N_STAGES + 1):
        e5 += K[j, i] * E5[j]
        e3 += K[j, i] * E3[j]
    return e5, e3


@kernel(error_model="numpy")
def error_norm(K, h, scale):
    """DOP853's error norm: |h| |e5|^2 / sqrt((|e5|^2 + 0.01 |e3|^2) n), RMS-scaled."""
    n = scale.shape[0]
    s5 = 0.0
    s3 = 0.0
    for i in range(n):
        e5, e3 = embedded_errors(K, i)
        e5 /= scale[i]
        e3 /= scale[i]
        s5 += e5 * e5
        s3 += e3 * e3
    n5 = math.sqrt(s5)
    n3 = math.sqrt(s3)
    n5, n3 = n5 * n5, n3 * n3           # np.linalg.norm(...)**2, as scipy
    if n5 == 0.0 and n3 == 0.0:
        return 0.0
    return abs(h) * n5 / math.sqrt((n5 + 0.01 * n3) * n)


@kernel(error_model="numpy")
def interpolate(F, y_old, x, out):
    """scipy's Dop853DenseOutput at x = (t - t_old) / h, same evaluation order."""
    n = y_old.shape[0]
    for i in range(n):
        v = 0.0
        for r in range(7):
            v += F[6 - r, i]
            v *= x if r % 2 == 0 else 1.0 - x
        out[i] = v + y_old[i]


# -- bounds ----------------------------------------------------------------------
@kernel
def bound_crossed(y, m, lim, st):
    """Whether y crosses a limit (|omega|, a wheel rate, eps^T m eps); the limit's
    index and the value go into st (|omega| rad/s, the rate, or sqrt(eps^T m eps)
    kg^1/2 m: each computed scaled, so that a state of 1e300 gives that number and
    not the inf of its square)."""
    om = y[OMEGA:OMEGA + 3]
    r = math.hypot(math.hypot(om[0], om[1]), om[2])
    if not r <= lim[LIM_OMEGA]:
        st[ST_WHICH], st[ST_VALUE] = LIM_OMEGA, r
        return True
    K = m.K
    _, _, o_gd, o_O, _, _ = state_starts(m.Nf, K)
    for j in range(K):
        if not abs(y[o_gd + j]) <= lim[LIM_WHEELS + j]:
            st[ST_WHICH], st[ST_VALUE] = LIM_WHEELS + j, y[o_gd + j]
            return True
        if not abs(y[o_O + j]) <= lim[LIM_WHEELS + K + j]:
            st[ST_WHICH], st[ST_VALUE] = LIM_WHEELS + K + j, y[o_O + j]
            return True
    if not _modal_square(y, m, 1.0) <= lim[LIM_MODAL]:
        st[ST_WHICH], st[ST_VALUE] = LIM_MODAL, modal_norm(y, m)
        return True
    return False


@kernel
def _modal_square(y, m, s):
    """eps^T m eps / s^2 at y (kg m^2 / s^2)."""
    N = m.N
    q = 0.0
    for k in range(N):
        if m.m_diagonal:
            q += m.m[k, k] * (y[EPS + k] / s) * (y[EPS + k] / s)
        else:
            for i in range(N):
                q += (y[EPS + k] / s) * m.m[k, i] * (y[EPS + i] / s)
    return q


@kernel
def modal_norm(y, m):
    """sqrt(eps^T m eps) at y (kg^1/2 m), scaled by the largest |eps_k| so that it
    does not overflow where its square does (NaN if eps is not finite)."""
    s = 0.0
    for k in range(m.N):
        a = abs(y[EPS + k])
        if not a <= s:
            s = a
    if s == 0.0 or not math.isfinite(s):
        return s
    q = _modal_square(y, m, s)
    return s * math.sqrt(q) if q >= 0.0 else math.nan


@kernel
def energy_at(y, m, w, out):
    """E = T + V (J) at y (one assembly of the inertia terms)."""
    state_energy_momentum(y, m, w, False, out)
    return out[DIAG_T] + out[DIAG_V]


@kernel
def energy_diverges(y, m, w, lim, st, out):
    """Whether |E - E0 - W| exceeds lim[LIM_ENERGY] times the largest of E, E0 and
    |W| seen so far (checked where a slice or segment ends)."""
    if lim[LIM_ENERGY] <= 0.0:
        return False
    E = energy_at(y, m, w, out)
    W = y[y.shape[0] - 1]
    sc = max(st[ST_ESCALE], abs(E), abs(W))
    st[ST_ESCALE] = sc
    resid = E - st[ST_E0] - W
    if not abs(resid) <= lim[LIM_ENERGY] * sc:
        st[ST_WHICH], st[ST_VALUE] = LIM_ENERGY, resid / sc if sc > 0 else np.inf
        return True
    return False
