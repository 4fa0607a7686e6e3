"""DOP853 on the equation without its linear modal part (Lawson's integrating
factor, docs/theory.md §9), in numba, run in slices like dop853.advance.

Over one step from (t_n, y_n) the state is written y(t_n + tau) = exp(tau L) v(tau)
with L the linear modal part (stiff_flow.py), so that

    v' = exp(−tau L) R(t_n + tau, exp(tau L) v),   R = f − L y,   v(0) = y_n,

and v is advanced by DOP853 (dop853.py's tableau, error estimate, step-size control
and interpolant): each stage state is exp(c_s h L) of DOP853's, each stage slope
exp(−c_s h L) of the remainder there; y_n+1 = exp(h L) v_n+1. When L = 0 it is
DOP853 itself. R is not stiff, so the step is set by the accuracy DOP853 measures,
not by the stability of its explicit stages at the top modal frequency. The error
estimate is mapped to y by exp(h L) before its norm (an error in v turns into an
error in y as the oscillators turn), and the dense output is exp(x h L) of v's.

Segments, inputs (profiles plus ``hold``), slices, limits, max_steps and the st /
ctl / lim arrays are dop853.advance's (its docstring); only the stages differ.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from ..dynamics.fast.jit import kernel
from .dop853 import (A, B, C, D, DONE, E3, E5, ERROR_EXPONENT, MAX_FACTOR, MAX_STEPS, MIN_FACTOR, N_STAGES,
                     NOT_FINITE, SAFETY, SLICE, STEP_TOO_SMALL, BOUND, CT_ATOL, CT_BETA, CT_CARRY, CT_MAX_STEPS,
                     CT_RTOL, CT_T_FINAL, ST_ERROLD, ST_H, ST_HCARRY, ST_KOUT, ST_NACC, ST_NFEV, ST_NREJ, ST_SEG,
                     ST_STARTED, ST_T, _bound_crossed, _energy_diverges, _interpolate, _rms, rhs)
from .stiff_flow import flow, oscillator_pair, subtract_linear

#: the scratch of the loop besides dop853.Buffers: v_new, kraw (the remainder at
#: y_new, the next step's first slope), e5, e3 (n,); coef (2, 16, n, 4) the flow's
#: oscillator coefficients at +C[s] h and −C[s] h; coef1 (2, n, 4) the same at one other time
Scratch = namedtuple("Scratch", ("v_new", "kraw", "e5", "e3", "coef", "coef1"))


def scratch(n_state: int, n_lin: int) -> Scratch:
    z = lambda: np.zeros(n_state)  # noqa: E731
    return Scratch(z(), z(), z(), z(), np.zeros((2, N_STAGES + 4, n_lin, 4)), np.zeros((2, n_lin, 4)))


@kernel
def _coefficients(lin, h, coef):
    """coef[0, s] = the oscillators' flow over C[s] h, coef[1, s] over −C[s] h."""
    for s in range(1, N_STAGES + 4):     # stage 0 (C = 0) is the identity, never used
        for j in range(lin.n):
            oscillator_pair(lin.w2[j], lin.a[j], C[s] * h, coef[0, s, j], coef[1, s, j])


@kernel
def _at(lin, tau, coef1):
    """The oscillators' flow over tau into coef1[0] (and over −tau into coef1[1])."""
    for j in range(lin.n):
        oscillator_pair(lin.w2[j], lin.a[j], tau, coef1[0, j], coef1[1, j])
    return coef1


@kernel(error_model="numpy")
def remainder(t, y, t_clamp, coupled, m, w, enc, hold, lin, fw, b, out):
    """out = R(t, y) = f(t, y) − L y (rhs's inputs)."""
    rhs(t, y, t_clamp, coupled, m, w, enc, hold, b.u, b.acc, out)
    subtract_linear(lin, y, out, fw)


@kernel(error_model="numpy")
def _stage(s, rows, y, t, h, t_clamp, coupled, m, w, enc, hold, lin, fw, b, x):
    """K[s] = exp(−C[s] h L) R(t + C[s] h, exp(C[s] h L)(y + h sum_j A[s, j] K[j]))."""
    K, ytmp = b.K, b.ytmp
    n = y.shape[0]
    for i in range(n):
        d = 0.0
        for j in range(rows):
            d += K[j, i] * A[s, j]
        ytmp[i] = y[i] + d * h
    flow(lin, x.coef[0, s], ytmp, ytmp, fw)
    remainder(t + C[s] * h, ytmp, t_clamp, coupled, m, w, enc, hold, lin, fw, b, K[s])
    flow(lin, x.coef[1, s], K[s], K[s], fw)


@kernel(error_model="numpy")
def _initial_step(t0, y0, f0, t_bound, rtol, atol, t_clamp, coupled, m, w, enc, hold, lin, fw, b, x):
    """dop853._initial_step (Hairer's starting step) on the equation of v."""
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
    c = _at(lin, h0, x.coef1)
    flow(lin, c[0], y1, y1, fw)
    remainder(t0 + h0, y1, t_clamp, coupled, m, w, enc, hold, lin, fw, b, f1)
    flow(lin, c[1], f1, f1, fw)
    for i in range(n):
        y1[i] = f1[i] - f0[i]
    d2 = _rms(y1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100 * h0, h1, interval)


@kernel(error_model="numpy")
def _error_norm(K, h, scale, lin, fw, x):
    """dop853._error_norm of the two embedded errors, each mapped to y by exp(h L)."""
    e5, e3 = x.e5, x.e3
    n = scale.shape[0]
    for i in range(n):
        a5 = 0.0
        a3 = 0.0
        for j in range(N_STAGES + 1):
            a5 += K[j, i] * E5[j]
            a3 += K[j, i] * E3[j]
        e5[i] = a5
        e3[i] = a3
    flow(lin, x.coef[0, N_STAGES], e5, e5, fw)     # C[12] = 1: the flow over h
    flow(lin, x.coef[0, N_STAGES], e3, e3, fw)
    s5 = 0.0
    s3 = 0.0
    for i in range(n):
        r5 = e5[i] / scale[i]
        r3 = e3[i] / scale[i]
        s5 += r5 * r5
        s3 += r3 * r3
    if s5 == 0.0 and s3 == 0.0:
        return 0.0
    return abs(h) * s5 / math.sqrt((s5 + 0.01 * s3) * n)


@kernel(error_model="numpy")
def _dense(t_old, h, t_clamp, coupled, m, w, enc, hold, lin, fw, b, x):
    """The interpolant's coefficients F (7, n) of v over the last step (three more stages)."""
    K, F, y_old, v_new = b.K, b.F, b.y, x.v_new
    n = y_old.shape[0]
    for s in range(N_STAGES + 1, N_STAGES + 4):
        _stage(s, s, y_old, t_old, h, t_clamp, coupled, m, w, enc, hold, lin, fw, b, x)
    for i in range(n):
        dy = v_new[i] - y_old[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2 * dy - h * (K[N_STAGES, i] + K[0, i])
        for r in range(4):
            d = 0.0
            for j in range(N_STAGES + 4):
                d += D[r, j] * K[j, i]
            F[3 + r, i] = h * d


@kernel(error_model="numpy")
def advance(coupled, m, w, enc, hold, b, st, edges, times, Y, ctl, lim, budget, lin, fw, x):
    """dop853.advance (same arguments, same returns) with the linear part ``lin``
    (stiff_flow.Linear) integrated exactly (module docstring); fw, x: its scratch."""
    rtol, atol, beta = ctl[CT_RTOL], ctl[CT_ATOL], ctl[CT_BETA]
    carry, max_steps, t_final = ctl[CT_CARRY] != 0.0, ctl[CT_MAX_STEPS], ctl[CT_T_FINAL]
    y, K, y_new, scale, v_new = b.y, b.K, b.y_new, b.scale, x.v_new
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
            remainder(a_, y, t_clamp, coupled, m, w, enc, hold, lin, fw, b, K[0])
            if carry and st[ST_HCARRY] > 0.0:
                st[ST_H] = min(st[ST_HCARRY], b_ - a_)
                st[ST_NFEV] += 1
            else:
                st[ST_H] = _initial_step(a_, y, K[0], b_, rtol, atol, t_clamp, coupled, m, w, enc, hold, lin,
                                         fw, b, x)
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
                _coefficients(lin, h, x.coef)
                for s in range(1, N_STAGES):
                    _stage(s, s, y, t, h, t_clamp, coupled, m, w, enc, hold, lin, fw, b, x)
                for i in range(n):
                    d = 0.0
                    for j in range(N_STAGES):
                        d += K[j, i] * B[j]
                    v_new[i] = y[i] + h * d
                flow(lin, x.coef[0, N_STAGES], v_new, y_new, fw)
                remainder(t + h, y_new, t_clamp, coupled, m, w, enc, hold, lin, fw, b, x.kraw)
                flow(lin, x.coef[1, N_STAGES], x.kraw, K[N_STAGES], fw)
                st[ST_NFEV] += N_STAGES
                for i in range(n):
                    scale[i] = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                err = _error_norm(K, h, scale, lin, fw, x)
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
                        st[ST_HCARRY] = h_try if h_try > h_abs else h_abs * factor
                    h_abs *= factor
                    st[ST_ERROLD] = max(err, 1e-4)
                    st[ST_NACC] += 1
                    break
                factor = SAFETY * err ** ERROR_EXPONENT
                if not factor > MIN_FACTOR:       # also a NaN error
                    factor = MIN_FACTOR
                h_abs *= factor
                rejected = True
                st[ST_NREJ] += 1
            for i in range(n):
                if not math.isfinite(y_new[i]):
                    st[ST_T], st[ST_KOUT] = t_new, k
                    return NOT_FINITE
            # output samples in (t, t_new]: exp(x h L) of v's interpolant
            dense = False
            while k < nt and times[k] <= t_new:
                xk = (times[k] - t) / h
                if xk == 1.0:
                    for i in range(n):
                        Y[k, i] = y_new[i]
                else:
                    if not dense:
                        _dense(t, h, t_clamp, coupled, m, w, enc, hold, lin, fw, b, x)
                        st[ST_NFEV] += 3
                        dense = True
                    _interpolate(b.F, y, xk, Y[k])
                    flow(lin, _at(lin, xk * h, x.coef1)[0], Y[k], Y[k], fw)
                k += 1
            for i in range(n):
                y[i] = y_new[i]
                K[0, i] = x.kraw[i]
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
