"""The linear modal part of the dynamics and its exact flow (docs/theory.md §9).

The explicit right-hand side f (docs/theory.md §4) takes the modal stiffness and
damping forces −(k eps + c epsdot) into Theta, the same slot as the modal force Q
(§3.4), and the accelerations are linear in Theta. So the stiff part of f is

    L y = −G (k eps + c_L epsdot)   (rows of the accelerations)   with  G = ∂f/∂Q,

G measured exactly from the kernel itself (f is affine in Q: one evaluation per
mode with a unit modal force), at the state where the part is taken. Its modal
block is the inverse of the effective modal mass M_eff (the Schur complement of the
platform's and the torque-driven wheel axes' blocks in the mass matrix, §5.1), so
with Phi from the symmetric eigenproblem k Phi = M_eff Phi W² (Phi^T M_eff Phi = 1)
and q = Phi^T M_eff eps the linear part is N independent damped oscillators

    q'' + 2 a q' + W² q = 0,    2 a = diag(Phi^T c Phi),

plus the platform's (and wheels') rates, which follow the modal rates linearly:
r' = T epsdot'_L with T = G_r M_eff, so r(tau) = r(0) + T (epsdot(tau) − epsdot(0)).
The flow exp(tau L) of that system is exact (closed-form 2×2 per mode); the rest of
c (its part off Phi's diagonal) and every non-linear term stay in the remainder
f − L y. Any L makes the scheme of lawson.py consistent; a good one makes the
remainder non-stiff, so this part only decides the step size, never the answer.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from ..dynamics.fast import workspace
from ..dynamics.fast.jit import kernel
from ..dynamics.inputs import input_starts
from ..dynamics.layout import EPS, starts
from . import dop853

#: n: oscillators in the flow (0: none, the scheme is DOP853); eps, epsdot: where the
#: modal coordinates and rates start in y (N each); Phi (N, n) eps = Phi q; P (n, N)
#: q = P eps (= Phi^T M_eff); w2, a (n,) rad²/s², 1/s; rows (r,) int64 the other rows
#: of y the flow moves; TPhi (r, n) their change per unit change of q'
Linear = namedtuple("Linear", ("n", "N", "eps", "epsdot", "Phi", "P", "w2", "a", "rows", "TPhi"))
#: scratch of the flow: q, qd, dq, dqd (n,)
FlowWork = namedtuple("FlowWork", ("q", "qd", "dq", "dqd"))


def no_linear_part(N: int, Nf: int) -> Linear:
    """The empty part (n = 0): the flow is the identity."""
    z = np.zeros((0, 0))
    return Linear(0, N, EPS, EPS + Nf, np.zeros((N, 0)), np.zeros((0, N)), np.zeros(0), np.zeros(0),
                  np.zeros(0, dtype=np.int64), z)


def flow_work(lin: Linear) -> FlowWork:
    return FlowWork(*(np.zeros(lin.n) for _ in range(4)))


def modal_response(run, y: np.ndarray, t: float) -> np.ndarray:
    """G (n_state, N): the change of dy/dt per unit modal force Q_i at (t, y),
    with the run's held inputs (f is affine in Q: docs/theory.md §3.4, §4.1)."""
    m, K, N = run.model, run.K, run.model.N
    q0 = input_starts(K, run.model.Nf)[4]
    w = workspace(m)
    n = y.shape[0]
    f0, f1 = np.empty(n), np.empty(n)
    u, acc = np.empty(run.nu), np.empty(run.buf.acc.shape[0])
    hold = run.u_hold.copy()
    dop853.rhs(t, y, np.inf, run.coupled, m, w, run.enc, hold, u, acc, f0)
    G = np.empty((n, N))
    for i in range(N):
        hold[q0 + i] += 1.0
        dop853.rhs(t, y, np.inf, run.coupled, m, w, run.enc, hold, u, acc, f1)
        hold[q0 + i] -= 1.0
        G[:, i] = f1 - f0
    return G


def linear_part(run, y: np.ndarray, t: float) -> tuple[Linear, str]:
    """The Linear part of the run's dynamics at (t, y) (module docstring), and a
    note for the run's messages ("" when all went as designed)."""
    m = run.model
    N, Nf, K = m.N, m.Nf, m.K
    if N == 0:
        return no_linear_part(N, Nf), ""
    G = modal_response(run, np.ascontiguousarray(y, dtype=float), t)
    if not np.all(np.isfinite(G)):
        # the state's derivative overflows (the run stops at its first slope, or a
        # limit refuses the state first): there is no linear part to speak of
        return no_linear_part(N, Nf), "stiff: the modal response is not finite at this state: no linear part"
    e, ed = EPS, EPS + Nf
    Ge = G[ed:ed + N]
    Ge = 0.5 * (Ge + Ge.T)
    try:
        C = np.linalg.cholesky(Ge)
    except np.linalg.LinAlgError:
        return no_linear_part(N, Nf), ("stiff: the modal response dy/dt per unit modal force is not positive "
                                       "definite under these hypotheses: no linear part taken out (DOP853's steps)")
    Meff = np.linalg.inv(Ge)
    Meff = 0.5 * (Meff + Meff.T)
    k = 0.5 * (m.k + m.k.T)
    # k Phi = M_eff Phi W²: with M_eff^-1 = C C^T, Phi = C Z for the eigenvectors Z of C^T k C
    w2, Z = np.linalg.eigh(C.T @ k @ C)
    Phi = C @ Z
    P = Phi.T @ Meff
    a = 0.5 * np.einsum("ij,ik,kj->j", Phi, m.c, Phi)
    w2 = np.maximum(w2, 0.0)        # k is positive semidefinite: a negative eigenvalue is round-off
    _, _, _, _, work, _ = starts(Nf, K)
    rows = np.array([i for i in range(G.shape[0]) if not (e <= i < ed + N or i == work)
                     and np.any(G[i] != 0.0)], dtype=np.int64)
    TPhi = G[rows] @ Meff @ Phi
    return Linear(N, N, e, ed, np.ascontiguousarray(Phi), np.ascontiguousarray(P), w2, a, rows,
                  np.ascontiguousarray(TPhi)), ""


def top_frequency(lin: Linear) -> float:
    """The largest natural frequency of the linear part, rad/s (0 when empty)."""
    return float(math.sqrt(lin.w2.max())) if lin.n else 0.0


# -- the flow (compiled) -----------------------------------------------------------
@kernel(error_model="numpy")
def oscillator_pair(w2, a, tau, plus, minus):
    """exp(±tau [[0, 1], [−w2, −2a]]) as (f11, f12, f21, f22) into plus and minus
    (4,) each: the exact flow of x'' + 2 a x' + w2 x = 0 forwards and backwards
    over tau (under-, critically and over-damped), from one sin, cos and exp."""
    d = w2 - a * a
    if d > 0.0:
        wd = math.sqrt(d)
        s, cc = math.sin(wd * tau) / wd, math.cos(wd * tau)
    elif d < 0.0:
        wd = math.sqrt(-d)
        s, cc = math.sinh(wd * tau) / wd, math.cosh(wd * tau)
    else:
        s, cc = tau, 1.0
    e = math.exp(-a * tau)
    plus[0] = e * (cc + a * s)
    plus[1] = e * s
    plus[2] = -w2 * e * s
    plus[3] = e * (cc - a * s)
    # over −tau: s odd, cc even, the exponential inverted (inf once it underflows:
    # said error_model, or numba would take the first caller's, and Python's raises
    # ZeroDivisionError; lawson.step_limit keeps the loop's steps far from that)
    e = 1.0 / e
    minus[0] = e * (cc - a * s)
    minus[1] = -e * s
    minus[2] = w2 * e * s
    minus[3] = e * (cc + a * s)


@kernel
def _project(lin, x, q, qd):
    """q = P eps, qd = P epsdot of the vector x (the oscillators' coordinates)."""
    e, ed, P = lin.eps, lin.epsdot, lin.P
    for j in range(lin.n):
        a = 0.0
        b = 0.0
        for i in range(lin.N):
            a += P[j, i] * x[e + i]
            b += P[j, i] * x[ed + i]
        q[j] = a
        qd[j] = b


@kernel
def _spread(lin, dq, dqd, sign, out):
    """out += sign (Phi dq into eps, Phi dqd into epsdot, TPhi dqd into the rows
    that follow the modal rates)."""
    e, ed, Phi = lin.eps, lin.epsdot, lin.Phi
    for i in range(lin.N):
        a = 0.0
        b = 0.0
        for j in range(lin.n):
            a += Phi[i, j] * dq[j]
            b += Phi[i, j] * dqd[j]
        out[e + i] += sign * a
        out[ed + i] += sign * b
    rows, TPhi = lin.rows, lin.TPhi
    for r in range(rows.shape[0]):
        a = 0.0
        for j in range(lin.n):
            a += TPhi[r, j] * dqd[j]
        out[rows[r]] += sign * a


@kernel
def flow(lin, coef, x, out, fw):
    """out = exp(tau L) x for the tau whose oscillator coefficients are coef (n, 4)
    (x and out may be one array): the modal part turned exactly, the rows that
    follow the modal rates moved with them (module docstring)."""
    for i in range(x.shape[0]):
        out[i] = x[i]
    if lin.n == 0:
        return
    _project(lin, x, fw.q, fw.qd)
    for j in range(lin.n):
        q, qd = fw.q[j], fw.qd[j]
        fw.dq[j] = coef[j, 0] * q + coef[j, 1] * qd - q
        fw.dqd[j] = coef[j, 2] * q + coef[j, 3] * qd - qd
    _spread(lin, fw.dq, fw.dqd, 1.0, out)


@kernel
def subtract_linear(lin, y, f, fw):
    """f −= L y: what is left of dy/dt = f once the linear part is taken out (L y:
    q' = qd into eps, q'' = −W² q − 2 a qd into epsdot and the rows that follow)."""
    if lin.n == 0:
        return
    _project(lin, y, fw.q, fw.qd)
    for j in range(lin.n):
        fw.dq[j] = fw.qd[j]
        fw.dqd[j] = -lin.w2[j] * fw.q[j] - 2.0 * lin.a[j] * fw.qd[j]
    _spread(lin, fw.dq, fw.dqd, -1.0, f)
