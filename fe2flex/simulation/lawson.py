"""The Lawson scheme's own pieces for step_loop.py: DOP853 on the equation
without its linear modal part (Lawson's integrating factor, docs/theory.md §9).

Over one step from (t_n, y_n) the state is written y(t_n + tau) = exp(tau L) v(tau)
with L the linear modal part (stiff_flow.py), so that

    v' = exp(−tau L) R(t_n + tau, exp(tau L) v),   R = f − L y,   v(0) = y_n,

and v is advanced by DOP853 (dop853.py's tableau, error estimate, step-size control
and interpolant, in step_loop.py's loop): each stage state is exp(c_s h L) of
DOP853's, each stage slope exp(−c_s h L) of the remainder there; y_n+1 = exp(h L)
v_n+1. When L = 0 it is DOP853 itself. R is not stiff, so the step is set by the
accuracy DOP853 measures, not by the stability of its explicit stages at the top
modal frequency. The error estimate is mapped to y by exp(h L) before its norm (an
error in v turns into an error in y as the oscillators turn), and the dense output
is exp(x h L) of v's.

Here: the scheme argument of step_loop.advance (Lawson: the linear part, its flow
work, the scheme's scratch and its longest step, step_limit), the flows'
coefficients over a step's stages, and the mapped error norm.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from ..dynamics.fast.jit import kernel
from .dop853 import C, N_STAGES, embedded_errors
from .stiff_flow import FlowWork, flow, oscillator_pair

#: the scratch of the scheme besides dop853.Buffers: v_new, kraw (the remainder at
#: y_new, the next step's first slope), e5, e3 (n,); coef (2, 16, N, 4) the flow's
#: oscillator coefficients at +C[s] h and −C[s] h; coef1 (2, N, 4) the same at one other time
Scratch = namedtuple("Scratch", ("v_new", "kraw", "e5", "e3", "coef", "coef1"))
#: step_loop.advance's ``scheme`` for this one: lin (stiff_flow.Linear), fw
#: (stiff_flow.FlowWork), x (Scratch), h_max (s, step_limit(lin))
Lawson = namedtuple("Lawson", ("lin", "fw", "x", "h_max"))
#: the most the backward flows exp(−c h L) of a step may amplify (their round-off
#: with them: 1e3 eps ~ 2e-13 of a stage's slope)
MAX_GROWTH = 1e3


def step_limit(lin) -> float:
    """The longest step (s) over which the backward flows exp(−tau L), tau <= h, grow
    by at most MAX_GROWTH: log(MAX_GROWTH) over the largest decay rate of the
    oscillators (a for an under-damped one, a + sqrt(a² − w²) for an over-damped
    one; inf without damping).

    Each stage slope is exp(−c h L) of the remainder: a mode that decays at rate r
    is amplified by e^(r c h) there, and the rows that follow the modal rates (the
    platform's rate) get that amplified part back only by cancellation when
    exp(h L) maps the step's end. Past e^(r h) ~ 1/eps that cancellation is all
    round-off, and the error estimate (mapped by the decaying exp(h L)) does not
    see it: on a free model with modal damping 0.5 (0.1-0.8 Hz) decaying from rest
    at rtol 1e-6, |omega| went from 1e-8 to 1e30 rad/s by t = 90 s
    (tests/test_stiff_integrator.py).
    Lightly damped models are not limited (the plate, damping 0.02 at 781 Hz:
    70 ms, against steps of ~1.5 ms)."""
    if lin.n == 0:
        return math.inf
    a = np.asarray(lin.a, dtype=float)
    rate = a + np.sqrt(np.maximum(a * a - np.asarray(lin.w2, dtype=float), 0.0))
    top = float(np.max(rate))
    return math.log(MAX_GROWTH) / top if top > 0.0 else math.inf


def scratch(n_state: int, n_modes: int) -> tuple[FlowWork, Scratch]:
    """The flow work and the Scratch for a state of n_state with up to n_modes
    oscillators (a linear part retaken at a later segment may have more or fewer:
    stiff_flow.linear_part takes all N modes or none)."""
    z = lambda: np.zeros(n_state)  # noqa: E731
    return (FlowWork(*(np.zeros(n_modes) for _ in range(4))),
            Scratch(z(), z(), z(), z(), np.zeros((2, N_STAGES + 4, n_modes, 4)), np.zeros((2, n_modes, 4))))


@kernel
def coefficients(lin, h, coef):
    """coef[0, s] = the oscillators' flow over C[s] h, coef[1, s] over −C[s] h."""
    for s in range(1, N_STAGES + 4):     # stage 0 (C = 0) is the identity, never used
        for j in range(lin.n):
            oscillator_pair(lin.w2[j], lin.a[j], C[s] * h, coef[0, s, j], coef[1, s, j])


@kernel
def at(lin, tau, coef1):
    """The oscillators' flow over tau into coef1[0] (and over −tau into coef1[1])."""
    for j in range(lin.n):
        oscillator_pair(lin.w2[j], lin.a[j], tau, coef1[0, j], coef1[1, j])
    return coef1


@kernel(error_model="numpy")
def error_norm(K, h, scale, lin, fw, x):
    """dop853.error_norm of the two embedded errors, each mapped to y by exp(h L)."""
    e5, e3 = x.e5, x.e3
    n = scale.shape[0]
    for i in range(n):
        e5[i], e3[i] = embedded_errors(K, i)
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
