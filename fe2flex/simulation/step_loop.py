"""The step-control loop of the compiled integrators, one for both schemes, run in
slices: DOP853 (dop853.py) and DOP853 with the linear modal part advanced exactly
(Lawson's integrating factor, lawson.py; docs/theory.md §9).

The ``scheme`` argument says which: DOP853 (None) or a lawson.Lawson tuple. Its
type decides, so that numba compiles only the scheme a run uses (a None-typed
argument makes ``scheme is DOP853`` a constant it prunes the other branch on, as
for dop853.EXPLICIT/COUPLED; a bool would compile both schemes into every loop).
The schemes differ only in their stages (f, or the remainder R = f − L y turned
by the oscillators' flows), in the error estimate (mapped to y by exp(h L)) and
in the dense output (exp(x h L) of v's interpolant); everything else is this
loop's (but for the Lawson scheme's longest step, lawson.step_limit): starting
step, carry across breakpoints, slice budget, max_steps,
minimum step, acceptance and rejection with the PI (beta) control, bounds, the
energy-divergence check and what a step that is not finite stops.

Two step-control options (``ctl``), both off reproduce solve_ivp step for step
with DOP853 (the tests check it):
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
Evaluations count as scipy counts them (two to start a segment, 12 per attempted
step, 3 for each step that holds an output time; an output time at a step's end
needs no extra stage: y_old + (y_new - y_old) is what scipy's interpolant gives
at x = 1).

Not finite: a state, or its slope, that is not finite stops the run
(NOT_FINITE, at the time of that state): no step from there can be finite (and
at t = 0 a slope that is not finite made a starting step of NaN, which no test
of its size ever stopped: the run went on to max_steps). A trial step whose
error is not finite (its stages, or the squares in its error norm, overflowed)
is shrunk as a too-large one is, by MIN_FACTOR: a step can be legitimately too
large to be finite and a shorter one succeed (a gimbal torque of 1e20 N m from
t = 1 s: the step carried over the jump overflows, shorter ones do not;
tests/test_simulation_bounds.py). Once the step is below NOT_FINITE_FLOOR = 1e-14 of the
time scale, max(|t|, the segment's length), it stops (NOT_FINITE at the step's
start): what overflows at steps that short is the model or its inputs, not the
step (a run with such steps takes 1e14 of them), and the floor is relative so
that it holds at t = 0, where the minimum step 10 spacing(t) is 5e-323 s.

``advance`` returns after at most ``budget`` evaluations (a slice), with its whole
state in ``st`` and the buffers, so that a call picks up where the last stopped:
Python gets control back (Ctrl-C, progress) as often as it asks.
"""
from __future__ import annotations

import math

import numpy as np

from ..dynamics.fast.jit import kernel
from .dop853 import (A, B, BOUND, C, CT_ATOL, CT_BETA, CT_CARRY, CT_MAX_STEPS, CT_RTOL, CT_T_FINAL, D, DONE,
                     ERROR_EXPONENT, MAX_FACTOR, MAX_STEPS, MIN_FACTOR, N_STAGES, NOT_FINITE, SAFETY, SLICE,
                     ST_ERROLD, ST_H, ST_HCARRY, ST_KOUT, ST_NACC, ST_NFEV, ST_NREJ, ST_SEG, ST_STARTED, ST_T,
                     ST_VALUE, ST_WHICH, STEP_TOO_SMALL, bound_crossed, energy_diverges, error_norm, interpolate, rhs,
                     rms)
from .lawson import at, coefficients
from .lawson import error_norm as lawson_error_norm
from .stiff_flow import flow, subtract_linear

#: the ``scheme`` argument of DOP853 itself (module docstring); the Lawson one is a lawson.Lawson
DOP853 = None
#: a trial step whose error is not finite is retried shorter while it is at least this
#: fraction of the time scale max(|t|, the segment) (module docstring)
NOT_FINITE_FLOOR = 1e-14
#: what st[ST_WHICH] says of a NOT_FINITE return: the state is not finite; its slope
#: is not (the state is); the trial steps from it were not, down to NOT_FINITE_FLOOR
#: (st[ST_VALUE]: the last one's step, s)
NF_STATE, NF_SLOPE, NF_TRIALS = range(3)


# -- the scheme's stages -------------------------------------------------------
# Only _stage and advance call rhs: numba links the code of every function a
# compiled function calls into its module and optimises them together, so the
# fewer that reach the right-hand side, the shorter the first compile (what the
# starting step and the dense output do around rhs is in helpers that do not call it).
@kernel(error_model="numpy")
def _linear_part_out(scheme, y, out):
    """out (f at y) −= L y for Lawson (R = f − L y, what it integrates); DOP853: f itself."""
    if scheme is not DOP853:
        subtract_linear(scheme.lin, y, out, scheme.fw)


@kernel(error_model="numpy")
def _stage(scheme, s, y, t, h, t_clamp, coupled, m, w, enc, hold, b):
    """K[s] from the first s stages of the step of h s from (t, y): DOP853's
    f(t + C[s] h, y + h sum_j A[s, j] K[j]); Lawson's exp(−C[s] h L) R(t + C[s] h,
    exp(C[s] h L)(y + h sum_j A[s, j] K[j])) (lawson.coefficients of h in x.coef)."""
    K, ytmp = b.K, b.ytmp
    n = y.shape[0]
    for i in range(n):
        d = 0.0
        for j in range(s):
            d += K[j, i] * A[s, j]
        ytmp[i] = y[i] + d * h
    if scheme is not DOP853:
        flow(scheme.lin, scheme.x.coef[0, s], ytmp, ytmp, scheme.fw)
    rhs(t + C[s] * h, ytmp, t_clamp, coupled, m, w, enc, hold, b.u, b.acc, K[s])
    if scheme is not DOP853:
        subtract_linear(scheme.lin, ytmp, K[s], scheme.fw)
        flow(scheme.lin, scheme.x.coef[1, s], K[s], K[s], scheme.fw)


@kernel(error_model="numpy")
def _trial_end(scheme, y, h, b):
    """The end of the trial step from y over h s into b.y_new (Lawson: v's end into
    x.v_new, turned by exp(h L) into y_new): y + h sum_j B[j] K[j]."""
    K = b.K
    v = b.y_new
    if scheme is not DOP853:
        v = scheme.x.v_new
    for i in range(y.shape[0]):
        d = 0.0
        for j in range(N_STAGES):
            d += K[j, i] * B[j]
        v[i] = y[i] + h * d
    if scheme is not DOP853:
        flow(scheme.lin, scheme.x.coef[0, N_STAGES], v, b.y_new, scheme.fw)


@kernel(error_model="numpy")
def _last_slope(scheme, b):
    """Lawson's K[N_STAGES] once f at y_new is in x.kraw: exp(−h L) of the remainder
    there (kept in x.kraw: the next step's first slope). DOP853: f there, already
    in K[N_STAGES]."""
    if scheme is not DOP853:
        x = scheme.x
        subtract_linear(scheme.lin, b.y_new, x.kraw, scheme.fw)
        flow(scheme.lin, x.coef[1, N_STAGES], x.kraw, b.K[N_STAGES], scheme.fw)


@kernel(error_model="numpy")
def _error(scheme, K, h, scale):
    """The trial step's error norm (dop853.error_norm; Lawson's mapped to y)."""
    if scheme is DOP853:
        return error_norm(K, h, scale)
    return lawson_error_norm(K, h, scale, scheme.lin, scheme.fw, scheme.x)


# -- the starting step: scipy's select_initial_step (Hairer's, order 7 estimator) -
@kernel(error_model="numpy")
def _initial_trial(scheme, y0, f0, interval, rtol, atol, b):
    """The first part of the starting step on the scheme's equation (Lawson: that
    of v): h0 from the norms of y0 and f0, and y1 = y0 + h0 f0 into b.ytmp
    (Lawson: turned by exp(h0 L)) where the caller evaluates f1 into b.K[1]."""
    n = y0.shape[0]
    y1, scale = b.ytmp, b.scale
    for i in range(n):
        scale[i] = atol + abs(y0[i]) * rtol
    d0 = rms(y0, scale)
    d1 = rms(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    if scheme is not DOP853:
        h0 = min(h0, scheme.h_max)          # its flows too (lawson.step_limit)
    for i in range(n):
        y1[i] = y0[i] + h0 * f0[i]
    if scheme is not DOP853:
        at(scheme.lin, h0, scheme.x.coef1)
        flow(scheme.lin, scheme.x.coef1[0], y1, y1, scheme.fw)
    return h0


@kernel(error_model="numpy")
def _initial_step(scheme, f0, h0, interval, b):
    """The starting step from h0 and f1 in b.K[1] (f at b.ytmp; Lawson: made v's slope)."""
    y1, f1, scale = b.ytmp, b.K[1], b.scale
    n = y1.shape[0]
    if scheme is not DOP853:
        subtract_linear(scheme.lin, y1, f1, scheme.fw)
        flow(scheme.lin, scheme.x.coef1[1], f1, f1, scheme.fw)
    d1 = rms(f0, scale)
    for i in range(n):
        y1[i] = f1[i] - f0[i]
    d2 = rms(y1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100 * h0, h1, interval)


# -- dense output ----------------------------------------------------------------
@kernel(error_model="numpy")
def _dense_coefficients(scheme, h, b):
    """The interpolant's coefficients F (7, n) of the last step, its three extra
    stages in K (Lawson: v's interpolant, from y to v's end x.v_new)."""
    K, F, y_old = b.K, b.F, b.y
    v_new = b.y_new
    if scheme is not DOP853:
        v_new = scheme.x.v_new
    for i in range(y_old.shape[0]):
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
def _sample(scheme, h, x, b, out):
    """out = the state at x = (t − t_old) / h of the last step: scipy's
    interpolant (y + (y_new − y) at x = 1: no extra stages); Lawson's exp(x h L)
    of v's (y_new at x = 1)."""
    y, y_new = b.y, b.y_new
    if x == 1.0:
        for i in range(y.shape[0]):
            if scheme is DOP853:
                out[i] = y[i] + (y_new[i] - y[i])
            else:
                out[i] = y_new[i]
    else:
        interpolate(b.F, y, x, out)
        if scheme is not DOP853:
            flow(scheme.lin, at(scheme.lin, x * h, scheme.x.coef1)[0], out, out, scheme.fw)


@kernel(error_model="numpy")
def _accept(scheme, at_edge, b):
    """The accepted step's end becomes the state (DOP853 at a segment's end:
    solve_ivp's last value, its interpolant at x = 1) and its slope the next first
    stage (Lawson: the remainder at y_new, v's slope at tau = 0)."""
    y, K, y_new = b.y, b.K, b.y_new
    n = y.shape[0]
    if scheme is DOP853:
        if at_edge:
            for i in range(n):
                y[i] = y[i] + (y_new[i] - y[i])
        else:
            for i in range(n):
                y[i] = y_new[i]
        for i in range(n):
            K[0, i] = K[N_STAGES, i]
    else:
        for i in range(n):
            y[i] = y_new[i]
            K[0, i] = scheme.x.kraw[i]


@kernel
def _finite(x):
    """Whether every element of x is finite."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


# -- the loop --------------------------------------------------------------------
@kernel(error_model="numpy")
def advance(scheme, coupled, m, w, enc, hold, b, st, edges, times, Y, ctl, lim, budget):
    """Integrate on from the state in (st, b) through the segments of ``edges``
    (restarting at each inner edge) until the last edge, for at most ``budget``
    evaluations. Fills Y[k] with the state at times[k] for the samples passed
    (st[ST_KOUT] is the next). scheme: DOP853 or a lawson.Lawson; coupled:
    dop853.EXPLICIT or COUPLED; m, w: KernelModel and workspace; enc:
    EncodedInputs.arrays(); hold (nu,) constant inputs added to the profiles; b:
    dop853.Buffers; ctl, lim: the control and limits arrays (dop853.py). Returns
    DONE, SLICE (call again), STEP_TOO_SMALL, NOT_FINITE, MAX_STEPS or BOUND
    (st[ST_WHICH])."""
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
            _linear_part_out(scheme, y, K[0])
            if not _finite(K[0]):
                st[ST_KOUT], st[ST_WHICH] = k, NF_SLOPE
                return NOT_FINITE
            if carry and st[ST_HCARRY] > 0.0:
                st[ST_H] = min(st[ST_HCARRY], b_ - a_)
                st[ST_NFEV] += 1
            else:
                h0 = _initial_trial(scheme, y, K[0], b_ - a_, rtol, atol, b)
                rhs(a_ + h0, b.ytmp, t_clamp, coupled, m, w, enc, hold, b.u, b.acc, K[1])
                st[ST_H] = _initial_step(scheme, K[0], h0, b_ - a_, b)
                st[ST_NFEV] += 2
            st[ST_STARTED] = 1.0
        t = st[ST_T]
        h_abs = st[ST_H]
        while t < b_:
            if st[ST_NFEV] >= nfev_stop:
                st[ST_T], st[ST_H], st[ST_KOUT] = t, h_abs, k
                return BOUND if energy_diverges(y, m, w, lim, st, b.diag) else SLICE
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            if not h_abs >= min_step:            # also a NaN step (none should come, but it would never end)
                h_abs = min_step
            rejected = False
            while True:
                if st[ST_NACC] + st[ST_NREJ] >= max_steps:
                    st[ST_T], st[ST_KOUT] = t, k
                    return MAX_STEPS
                if h_abs < min_step:
                    st[ST_T], st[ST_KOUT] = t, k
                    return STEP_TOO_SMALL
                if scheme is not DOP853:
                    if h_abs > scheme.h_max:      # lawson.step_limit
                        h_abs = scheme.h_max
                h_try = h_abs
                t_new = t + h_abs
                if t_new > b_:
                    t_new = b_
                h = t_new - t
                h_abs = abs(h)
                if scheme is not DOP853:
                    coefficients(scheme.lin, h, scheme.x.coef)
                for s in range(1, N_STAGES):
                    _stage(scheme, s, y, t, h, t_clamp, coupled, m, w, enc, hold, b)
                _trial_end(scheme, y, h, b)
                if scheme is DOP853:
                    rhs(t + h, y_new, t_clamp, coupled, m, w, enc, hold, b.u, b.acc, K[N_STAGES])
                else:
                    rhs(t + h, y_new, t_clamp, coupled, m, w, enc, hold, b.u, b.acc, scheme.x.kraw)
                    _last_slope(scheme, b)
                st[ST_NFEV] += N_STAGES
                for i in range(n):
                    scale[i] = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                err = _error(scheme, K, h, scale)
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
                if not math.isfinite(err) and h_abs < NOT_FINITE_FLOOR * max(abs(t), b_ - a_):
                    st[ST_T], st[ST_H], st[ST_KOUT] = t, h_abs, k
                    st[ST_WHICH], st[ST_VALUE] = NF_TRIALS, h
                    return NOT_FINITE
            # y_new and its slope (the next step's first stage; Lawson's K[N_STAGES]
            # is exp(-h L) of it, not finite when it is not)
            if not (_finite(y_new) and _finite(K[N_STAGES])):
                st[ST_T], st[ST_KOUT] = t_new, k
                st[ST_WHICH] = NF_STATE if not _finite(y_new) else NF_SLOPE
                return NOT_FINITE
            # output samples in (t, t_new]
            dense = False
            while k < nt and times[k] <= t_new:
                x = (times[k] - t) / h
                if x != 1.0 and not dense:
                    for s in range(N_STAGES + 1, N_STAGES + 4):
                        _stage(scheme, s, y, t, h, t_clamp, coupled, m, w, enc, hold, b)
                    _dense_coefficients(scheme, h, b)
                    st[ST_NFEV] += 3
                    dense = True
                _sample(scheme, h, x, b, Y[k])
                k += 1
            _accept(scheme, t_new >= b_, b)
            t = t_new
            if bound_crossed(y, m, lim, st):
                st[ST_T], st[ST_H], st[ST_KOUT] = t, h_abs, k
                return BOUND
        st[ST_T], st[ST_H], st[ST_KOUT] = t, h_abs, k
        st[ST_SEG] += 1.0
        st[ST_STARTED] = 0.0
        if energy_diverges(y, m, w, lim, st, b.diag):
            return BOUND
    return DONE
