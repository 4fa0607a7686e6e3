"""The compiled integrator loop: DOP853 in numba around the numba right-hand side.

scipy's solve_ivp costs about 20 us of Python per right-hand-side evaluation, more
than the kernel itself (fe2flex.dynamics.fast) at small N. This module runs the
whole scenario in one compiled call: the input profiles are evaluated from their
numeric encoding (inputs.encode_inputs), the kernel from
Dynamics.compiled_rhs() is called directly, and the output samples come from the
method's dense output.

The method is DOP853 exactly as scipy.integrate implements it (Hairer, Norsett &
Wanner, Solving ODEs I, section II.10; scipy's rk.py): the same coefficients
(imported from scipy, so they cannot drift), the same 5th/3rd-order blended error
estimate, RMS norm, initial step (common.select_initial_step), step-size factors
(safety 0.9, within 0.2..10, no growth right after a rejection), minimum step,
7th-order interpolant and its evaluation order. The same rtol/atol therefore give
the same steps up to round-off, and the number of evaluations counts the same way
(two to start each segment, 12 per attempted step, 3 for each step that holds an
output time; an output time at a step's end needs no extra stage, its value is
y_old + (y_new - y_old), what scipy's interpolant gives at x = 1).

Segments between input breakpoints are integrated as run.py does with solve_ivp:
a fresh start at each breakpoint, and the inputs of a segment that ends at a
breakpoint b evaluated no later than b_left = b - 1e-13 max(1, |b|) (profiles are
right-continuous; the last stage at b belongs to the segment before the jump).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.integrate._ivp import dop853_coefficients as _dop

from ..dynamics.fast import coupled_kernel, explicit_kernel
from .profiles import CONSTANT, RAMP, SINE, STEP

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

#: status codes of run_dop853
OK, STEP_TOO_SMALL, NOT_FINITE = 0, 1, 2
STATUS_MESSAGES = {STEP_TOO_SMALL: "Required step size is less than spacing between numbers.",
                   NOT_FINITE: "non-finite state"}
SUCCESS_MESSAGE = "The solver successfully reached the end of the integration interval."


def loop_arguments(dyn, enc) -> tuple:
    """(coupled, kargs, nacc, enc arrays, nu): the leading arguments of run_dop853
    and evaluate for the Dynamics ``dyn`` (numba backend) and its scenario's
    EncodedInputs ``enc``."""
    kernel, kargs, nacc = dyn.compiled_rhs()
    return kernel is coupled_kernel, kargs, nacc, enc.arrays(), enc.size


# -- inputs --------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def profile_value(t, kind, start, count, params):
    """u(t) of one profile from its code and parameters, with exactly the
    arithmetic of profiles.py (same operations in the same order)."""
    p = params[start:start + count]
    if kind == CONSTANT:
        return p[0]
    if kind == STEP:                        # time, after, before
        return p[1] if t >= p[0] else p[2]
    if kind == RAMP:                        # start, end, after, before
        if t <= p[0]:
            return p[3]
        if t >= p[1]:
            return p[2]
        return p[3] + (p[2] - p[3]) * (t - p[0]) / (p[1] - p[0])
    if kind == SINE:                        # amplitude, frequency, phase, offset
        return p[3] + p[0] * math.sin(2.0 * math.pi * p[1] * t + p[2])
    # TABLE: n times then n values; i = the last time <= t (bisect_right - 1)
    n = count // 2
    i = -1
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if t < p[mid]:
            hi = mid
        else:
            lo = mid + 1
    i = lo - 1
    if i < 0:
        return p[n]
    if i >= n - 1:
        return p[2 * n - 1]
    return p[n + i] + (p[n + i + 1] - p[n + i]) * (t - p[i]) / (p[i + 1] - p[i])


@njit(cache=True, error_model="numpy")
def input_vector(t, kind, start, count, params, prof, slot, weight, u):
    """Fill u (the kernel's input vector) at time t from an EncodedInputs' arrays."""
    for i in range(u.shape[0]):
        u[i] = 0.0
    for m in range(prof.shape[0]):
        p = prof[m]
        u[slot[m]] += weight[m] * profile_value(t, kind[p], start[p], count[p], params)


# -- the loop ------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _f(t, y, t_clamp, coupled, kargs, enc, u, acc, out):
    """out = dy/dt at (t, y), the inputs evaluated at min(t, t_clamp)."""
    kind, start, count, params, prof, slot, weight = enc
    input_vector(t if t < t_clamp else t_clamp, kind, start, count, params, prof, slot, weight, u)
    ints, small, vecs, L, S, G6, P3, H6, minv, mmat, kmat, cmat, XL = kargs
    if coupled:
        coupled_kernel(y, u, ints, small, vecs, L, S, G6, P3, H6, minv, mmat, kmat, cmat, XL, out, acc)
    else:
        explicit_kernel(y, u, ints, small, vecs, L, S, G6, P3, H6, minv, mmat, kmat, cmat, XL, out, acc)


@njit(cache=True, error_model="numpy")
def evaluate(coupled, kargs, nacc, enc, nu, t, y):
    """(dy/dt, acc) at (t, y) as the loop evaluates them (inputs at t, no clamp):
    acc = [a, omegadot, epsddot, gammaddot, Omegadot, gimbal_torque, spin_torque]."""
    u = np.empty(nu)
    acc = np.empty(nacc)
    out = np.empty(y.shape[0])
    _f(t, y, np.inf, coupled, kargs, enc, u, acc, out)
    return out, acc


@njit(cache=True, error_model="numpy")
def _rms(x, scale):
    s = 0.0
    for i in range(x.shape[0]):
        r = x[i] / scale[i]
        s += r * r
    return math.sqrt(s) / math.sqrt(x.shape[0])


@njit(cache=True, error_model="numpy")
def _initial_step(t0, y0, f0, t_bound, rtol, atol, t_clamp, coupled, kargs, enc, u, acc, y1, f1, scale):
    """scipy's select_initial_step (Hairer's starting step, order 7 estimator)."""
    n = y0.shape[0]
    interval = abs(t_bound - t0)
    for i in range(n):
        scale[i] = atol + abs(y0[i]) * rtol
    d0 = _rms(y0, scale)
    d1 = _rms(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n):
        y1[i] = y0[i] + h0 * f0[i]
    _f(t0 + h0, y1, t_clamp, coupled, kargs, enc, u, acc, f1)
    for i in range(n):
        y1[i] = f1[i] - f0[i]
    d2 = _rms(y1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100 * h0, h1, interval)


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def _stage(K, s, rows, y, t, h, t_clamp, coupled, kargs, enc, u, acc, ytmp):
    """K[s] = f(t + C[s] h, y + h sum_j A[s, j] K[j]) over the first ``rows`` stages."""
    n = y.shape[0]
    for i in range(n):
        d = 0.0
        for j in range(rows):
            d += K[j, i] * A[s, j]
        ytmp[i] = y[i] + d * h
    _f(t + C[s] * h, ytmp, t_clamp, coupled, kargs, enc, u, acc, K[s])


@njit(cache=True, error_model="numpy")
def _dense(K, F, y_old, y_new, t_old, h, t_clamp, coupled, kargs, enc, u, acc, ytmp):
    """The interpolant's coefficients F (7, n) of the last step (three more stages)."""
    n = y_old.shape[0]
    for s in range(N_STAGES + 1, N_STAGES + 4):
        _stage(K, s, s, y_old, t_old, h, t_clamp, coupled, kargs, enc, u, acc, ytmp)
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


@njit(cache=True, error_model="numpy")
def _interpolate(F, y_old, x, out):
    """scipy's Dop853DenseOutput at x = (t - t_old) / h, same evaluation order."""
    n = y_old.shape[0]
    for i in range(n):
        v = 0.0
        for r in range(7):
            v += F[6 - r, i]
            v *= x if r % 2 == 0 else 1.0 - x
        out[i] = v + y_old[i]


@njit(cache=True, error_model="numpy")
def run_dop853(coupled, kargs, nacc, enc, nu, y0, edges, times, rtol, atol, Y):
    """Integrate from edges[0] to edges[-1], restarting at every inner edge, and
    fill Y[k] (k >= 1) with the state at times[k] (times[0] = edges[0], Y[0] = y0
    given). coupled: which kernel (fast.coupled_kernel or explicit_kernel); kargs:
    its packed model arrays; enc: EncodedInputs.arrays(); nu: its size.
    Returns (status, t at the end or the failure, nfev, accepted steps, rejected
    steps); status OK, STEP_TOO_SMALL or NOT_FINITE."""
    n = y0.shape[0]
    nt = times.shape[0]
    K = np.empty((N_STAGES + 4, n))
    F = np.empty((7, n))
    y = y0.copy()
    y_new = np.empty(n)
    ytmp = np.empty(n)
    ytmp2 = np.empty(n)
    scale = np.empty(n)
    u = np.empty(nu)
    acc = np.empty(nacc)
    nfev = 0
    n_acc = 0
    n_rej = 0
    k = 1
    t_end = edges[-1]
    for seg in range(edges.shape[0] - 1):
        a, b = edges[seg], edges[seg + 1]
        t_clamp = np.inf if b == t_end else b - 1e-13 * max(1.0, abs(b))
        t = a
        _f(t, y, t_clamp, coupled, kargs, enc, u, acc, K[0])
        h_abs = _initial_step(t, y, K[0], b, rtol, atol, t_clamp, coupled, kargs, enc, u, acc,
                              ytmp, K[1], scale)
        nfev += 2
        while t < b:
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            if h_abs < min_step:
                h_abs = min_step
            rejected = False
            while True:
                if h_abs < min_step:
                    return STEP_TOO_SMALL, t, nfev, n_acc, n_rej
                t_new = t + h_abs
                if t_new > b:
                    t_new = b
                h = t_new - t
                h_abs = abs(h)
                for s in range(1, N_STAGES):
                    _stage(K, s, s, y, t, h, t_clamp, coupled, kargs, enc, u, acc, ytmp)
                for i in range(n):
                    d = 0.0
                    for j in range(N_STAGES):
                        d += K[j, i] * B[j]
                    y_new[i] = y[i] + h * d
                _f(t + h, y_new, t_clamp, coupled, kargs, enc, u, acc, K[N_STAGES])
                nfev += N_STAGES
                for i in range(n):
                    scale[i] = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                err = _error_norm(K, h, scale)
                if err < 1.0:
                    if err == 0.0:
                        factor = MAX_FACTOR
                    else:
                        factor = SAFETY * err ** ERROR_EXPONENT
                        if not factor < MAX_FACTOR:
                            factor = MAX_FACTOR
                    if rejected and not factor < 1.0:
                        factor = 1.0
                    h_abs *= factor
                    n_acc += 1
                    break
                factor = SAFETY * err ** ERROR_EXPONENT
                if not factor > MIN_FACTOR:       # also a NaN error: Python's max(0.2, nan)
                    factor = MIN_FACTOR
                h_abs *= factor
                rejected = True
                n_rej += 1
            # output samples in (t, t_new], and the segment's end state
            dense = False
            while k < nt and times[k] <= t_new:
                x = (times[k] - t) / h
                if x == 1.0:
                    for i in range(n):
                        Y[k, i] = y[i] + (y_new[i] - y[i])
                else:
                    if not dense:
                        _dense(K, F, y, y_new, t, h, t_clamp, coupled, kargs, enc, u, acc, ytmp)
                        nfev += 3
                        dense = True
                    _interpolate(F, y, x, Y[k])
                k += 1
            if t_new >= b:
                # solve_ivp's last value of the segment: its interpolant at b (x = 1)
                for i in range(n):
                    ytmp2[i] = y[i] + (y_new[i] - y[i])
                    y[i] = ytmp2[i]
            else:
                for i in range(n):
                    y[i] = y_new[i]
            for i in range(n):
                K[0, i] = K[N_STAGES, i]
            t = t_new
        for i in range(n):
            if not math.isfinite(y[i]):
                return NOT_FINITE, b, nfev, n_acc, n_rej
    return OK, t_end, nfev, n_acc, n_rej
