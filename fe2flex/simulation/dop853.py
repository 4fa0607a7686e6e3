"""DOP853 in numba around the compiled right-hand side, run in slices.

The method is DOP853 as scipy.integrate implements it (Hairer, Norsett & Wanner,
Solving ODEs I, section II.10; scipy's rk.py): the same coefficients (imported
from scipy, so they cannot drift), the same 5th/3rd-order blended error estimate,
RMS norm, initial step (common.select_initial_step), step-size factors (safety
0.9, within 0.2..10, no growth right after a rejection), minimum step, 7th-order
interpolant and its evaluation order. Evaluations count as scipy counts them (two
to start a segment, 12 per attempted step, 3 for each step that holds an output
time; an output time at a step's end needs no extra stage: y_old + (y_new -
y_old) is what scipy's interpolant gives at x = 1).

Two step-control options (``control`` below), both off reproduce solve_ivp step
for step (the tests check it):
- ``beta``: Hairer's stabilised (PI) step control (Solving ODEs I, section IV.2;
  dop853.f's BETA): the factor err^(-1/8) becomes err^(-1/8 + beta/5) errold^beta
  with errold the previous accepted step's error (floored at 1e-4);
- ``carry``: at an input breakpoint the step size the controller last proposed is
  kept instead of a fresh starting step.

Segments between input breakpoints (``edges``) are integrated as run.py does with
solve_ivp: a restart at each breakpoint (the derivative is evaluated anew), and
the inputs of a segment that ends at a breakpoint b evaluated no later than
b - 1e-13 max(1, |b|) (profiles are right-continuous; the last stage at b belongs
to the segment before the jump). The inputs are the scenario's profiles plus a
constant vector ``hold`` (what a controller commands over the segment).

``advance`` returns after at most ``budget`` evaluations (a slice), with its whole
state in ``st`` and the buffers, so that a call picks up where the last stopped:
Python gets control back (Ctrl-C, progress) as often as it asks.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop

from ..dynamics.fast import coupled_kernel, explicit_kernel
from ..dynamics.fast.diagnostics import DIAG_T, DIAG_V, energy_momentum
from ..dynamics.fast.jit import allocating, kernel, state_starts
from ..dynamics.fast.rate import rotation
from ..dynamics.fast.terms import inertia_terms, modal_sums
from ..dynamics.layout import EPS, OMEGA, QUATERNION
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

#: what advance returns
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
def _rms(x, scale):
    s = 0.0
    for i in range(x.shape[0]):
        r = x[i] / scale[i]
        s += r * r
    return math.sqrt(s) / math.sqrt(x.shape[0])


@kernel(error_model="numpy")
def _initial_step(t0, y0, f0, t_bound, rtol, atol, t_clamp, coupled, m, w, enc, hold, b):
    """scipy's select_initial_step (Hairer's starting step, order 7 estimator)."""
    n = y0.shape[0]
    y1, f1, scale = b.ytmp, b.K[1], b.scale
    interval = abs(t_bound - t0)
    for i in range(n):
        scale[i] = atol + abs(y0[i]) * rtol
    d0 = _rms(y0, scale)
    d1 = _rms(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n):
        y1[i] = y0[i] + h0 * f0[i]
    rhs(t0 + h0, y1, t_clamp, coupled, m, w, enc, hold, b.u, b.acc, f1)
    for i in range(n):
        y1[i] = f1[i] - f0[i]
    d2 = _rms(y1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100 * h0, h1, interval)


@kernel(error_model="numpy")
def _error_norm(K, h, scale):
    """DOP853's error norm: |h| |e5|^2 / sqrt((|e5|^2 + 0.01 |e3|^2) n), RMS-scaled."""
    n = scale.shape[0]
    s5 = 0.0
    s3 = 0.0
    for i in range(n):
        e5 = 0.0
        e3 = 0.0
        for j in range(N_STAGES + 1):
            e5 += K[j, i] * E5[j]
            e3 += K[j, i] * E3[j]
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
def _stage(K, s, rows, y, t, h, t_clamp, coupled, m, w, enc, hold, b):
    """K[s] = f(t + C[s] h, y + h sum_j A[s, j] K[j]) over the first ``rows`` stages."""
    n = y.shape[0]
    ytmp = b.ytmp
    for i in range(n):
        d = 0.0
        for j in range(rows):
            d += K[j, i] * A[s, j]
        ytmp[i] = y[i] + d * h
    rhs(t + C[s] * h, ytmp, t_clamp, coupled, m, w, enc, hold, b.u, b.acc, K[s])


@kernel(error_model="numpy")
def _dense(t_old, h, t_clamp, coupled, m, w, enc, hold, b):
    """The interpolant's coefficients F (7, n) of the last step (three more stages)."""
    K, F, y_old, y_new = b.K, b.F, b.y, b.y_new
    n = y_old.shape[0]
    for s in range(N_STAGES + 1, N_STAGES + 4):
        _stage(K, s, s, y_old, t_old, h, t_clamp, coupled, m, w, enc, hold, b)
    for i in range(n):
        dy = y_new[i] - y_old[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2 * dy - h * (K[N_STAGES, i] + K[0, i])
        for r in range(4):
            d = 0.0
            for j in range(N_STAGES + 4):
                d += D[r, j] * K[j, i]
            F[3 + r, i] = h * d


@kernel(error_model="numpy")
def _interpolate(F, y_old, x, out):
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
def _bound_crossed(y, m, lim, st):
    """Whether y crosses a limit (|omega|, a wheel rate, eps^T m eps); the limit's
    index and the value go into st."""
    om = y[OMEGA:OMEGA + 3]
    r = math.sqrt(om[0] * om[0] + om[1] * om[1] + om[2] * om[2])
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
    N = m.N
    q = 0.0
    for k in range(N):
        if m.m_diagonal:
            q += m.m[k, k] * y[EPS + k] * y[EPS + k]
        else:
            for i in range(N):
                q += y[EPS + k] * m.m[k, i] * y[EPS + i]
    if not q <= lim[LIM_MODAL]:
        st[ST_WHICH], st[ST_VALUE] = LIM_MODAL, q
        return True
    return False



@kernel
def energy_at(y, m, w, out):
    """E = T + V (J) at y (one assembly of the inertia terms)."""
    N = m.N
    modal_sums(m, y[EPS:EPS + N], y[EPS + m.Nf:EPS + m.Nf + N], w, False)
    inertia_terms(y, m, w)
    rotation(y[QUATERNION:QUATERNION + 4], w.R)
    energy_momentum(y, m, w, w.R, out)
    return out[DIAG_T] + out[DIAG_V]


@kernel
def _energy_diverges(y, m, w, lim, st, out):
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


# -- the loop --------------------------------------------------------------------
@kernel(error_model="numpy")
def advance(coupled, m, w, enc, hold, b, st, edges, times, Y, ctl, lim, budget):
    """Integrate on from the state in (st, b) through the segments of ``edges``
    (restarting at each inner edge) until the last edge, for at most ``budget``
    evaluations. Fills Y[k] with the state at times[k] for the samples passed
    (st[ST_KOUT] is the next). coupled: EXPLICIT or COUPLED; m, w: KernelModel and
    workspace; enc: EncodedInputs.arrays(); hold (nu,) constant inputs added to
    the profiles; ctl, lim: the control and limits arrays. Returns DONE, SLICE
    (call again), STEP_TOO_SMALL, NOT_FINITE, MAX_STEPS or BOUND (st[ST_WHICH])."""
    rtol, atol, beta = ctl[CT_RTOL], ctl[CT_ATOL], ctl[CT_BETA]
    carry, max_steps, t_final = ctl[CT_CARRY] != 0.0, ctl[CT_MAX_STEPS], ctl[CT_T_FINAL]
    y, K, y_new, scale = b.y, b.K, b.y_new, b.scale
    n = y.shape[0]
    nt = times.shape[0]
    nfev_stop = st[ST_NFEV] + budget
    k = int(st[ST_KOUT])
    exponent = ERROR_EXPONENT + 0.2 * beta
    while st[ST_SEG] < edges.shape[0] - 1:
        seg = int(st[ST_SEG])
        a_, b_ = edges[seg], edges[seg + 1]
        t_clamp = np.inf if b_ == t_final else b_ - 1e-13 * max(1.0, abs(b_))
        if st[ST_STARTED] == 0.0:
            st[ST_T] = a_
            rhs(a_, y, t_clamp, coupled, m, w, enc, hold, b.u, b.acc, K[0])
            if carry and st[ST_HCARRY] > 0.0:
                st[ST_H] = min(st[ST_HCARRY], b_ - a_)
                st[ST_NFEV] += 1
            else:
                st[ST_H] = _initial_step(a_, y, K[0], b_, rtol, atol, t_clamp, coupled, m, w, enc, hold, b)
                st[ST_NFEV] += 2
            st[ST_STARTED] = 1.0
        t = st[ST_T]
        h_abs = st[ST_H]
        while t < b_:
            if st[ST_NFEV] >= nfev_stop:
                st[ST_T], st[ST_H], st[ST_KOUT] = t, h_abs, k
                return BOUND if _energy_diverges(y, m, w, lim, st, b.diag) else SLICE
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            if h_abs < min_step:
                h_abs = min_step
            rejected = False
            while True:
                if st[ST_NACC] + st[ST_NREJ] >= max_steps:
                    st[ST_T], st[ST_KOUT] = t, k
                    return MAX_STEPS
                if h_abs < min_step:
                    st[ST_T], st[ST_KOUT] = t, k
                    return STEP_TOO_SMALL
                h_try = h_abs
                t_new = t + h_abs
                if t_new > b_:
                    t_new = b_
                h = t_new - t
                h_abs = abs(h)
                for s in range(1, N_STAGES):
                    _stage(K, s, s, y, t, h, t_clamp, coupled, m, w, enc, hold, b)
                for i in range(n):
                    d = 0.0
                    for j in range(N_STAGES):
                        d += K[j, i] * B[j]
                    y_new[i] = y[i] + h * d
                rhs(t + h, y_new, t_clamp, coupled, m, w, enc, hold, b.u, b.acc, K[N_STAGES])
                st[ST_NFEV] += N_STAGES
                for i in range(n):
                    scale[i] = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                err = _error_norm(K, h, scale)
                if err < 1.0:
                    if err == 0.0:
                        factor = MAX_FACTOR
                    else:
                        factor = SAFETY * err ** exponent
                        if beta != 0.0:
                            factor *= st[ST_ERROLD] ** beta
                        if not factor < MAX_FACTOR:
                            factor = MAX_FACTOR
                    if rejected and not factor < 1.0:
                        factor = 1.0
                    if t_new >= b_:
                        # to carry over the breakpoint: the step the segment's end
                        # cut short (its error, and so its factor, are no guide)
                        st[ST_HCARRY] = h_try if h_try > h_abs else h_abs * factor
                    h_abs *= factor
                    st[ST_ERROLD] = max(err, 1e-4)
                    st[ST_NACC] += 1
                    break
                factor = SAFETY * err ** ERROR_EXPONENT
                if not factor > MIN_FACTOR:       # also a NaN error: Python's max(0.2, nan)
                    factor = MIN_FACTOR
                h_abs *= factor
                rejected = True
                st[ST_NREJ] += 1
            for i in range(n):
                if not math.isfinite(y_new[i]):
                    st[ST_T], st[ST_KOUT] = t_new, k
                    return NOT_FINITE
            # output samples in (t, t_new]
            dense = False
            while k < nt and times[k] <= t_new:
                x = (times[k] - t) / h
                if x == 1.0:
                    for i in range(n):
                        Y[k, i] = y[i] + (y_new[i] - y[i])
                else:
                    if not dense:
                        _dense(t, h, t_clamp, coupled, m, w, enc, hold, b)
                        st[ST_NFEV] += 3
                        dense = True
                    _interpolate(b.F, y, x, Y[k])
                k += 1
            if t_new >= b_:
                # solve_ivp's last value of the segment: its interpolant at b (x = 1)
                for i in range(n):
                    y[i] = y[i] + (y_new[i] - y[i])
            else:
                for i in range(n):
                    y[i] = y_new[i]
            for i in range(n):
                K[0, i] = K[N_STAGES, i]
            t = t_new
            if _bound_crossed(y, m, lim, st):
                st[ST_T], st[ST_H], st[ST_KOUT] = t, h_abs, k
                return BOUND
        st[ST_T], st[ST_H], st[ST_KOUT] = t, h_abs, k
        st[ST_SEG] += 1.0
        st[ST_STARTED] = 0.0
        if _energy_diverges(y, m, w, lim, st, b.diag):
            return BOUND
    return DONE
