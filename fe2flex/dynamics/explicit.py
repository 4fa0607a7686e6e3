"""The explicit solution of MODEL.md section 4 (the paper's eq. 4-5).

epsddot is eliminated with the constant m^-1, the 6x6 system in (a, omegadot) is
solved by its Schur complement, and torque-driven wheel axes are folded into J_T
and Psi through their starred accelerations. Cost O(N^2) per call (the sums are
in terms.py) plus 3x3 algebra.
"""
from __future__ import annotations

import numpy as np

from ..model import skew
from .solution import ACCEL, NONE, TORQUE, Accelerations
from .terms import Constants, Terms


def solve_explicit(C: Constants, T: Terms, gmode: np.ndarray, smode: np.ndarray,
                   gval: np.ndarray, sval: np.ndarray) -> Accelerations:
    """Accelerations and motor torques from the terms at one state. gmode, smode
    (K,) codes TORQUE | ACCEL | NONE; gval, sval (K,) the torque (N m) or the
    prescribed acceleration (rad/s^2) of each gimbal and spin."""
    g_axes, s = C.g, T.s
    tg, ag = gmode == TORQUE, gmode == ACCEL
    ts, as_ = smode == TORQUE, smode == ACCEL
    Psi = T.Psi0.copy()
    Jp = T.JT.copy()
    # torque-driven: gammaddot = (G + bg)/Yg - g.omegadot, Omegadot = (S + bs)/Iws - s.omegadot
    Psi -= (gval + T.bg)[tg] @ g_axes[tg] + (sval + T.bs)[ts] @ s[ts]
    Jp -= (np.einsum("j,ja,jb->ab", C.Yg[tg], g_axes[tg], g_axes[tg])
           + np.einsum("j,ja,jb->ab", C.Iws[ts], s[ts], s[ts]))
    Psi -= T.gcol[:, ag] @ gval[ag] + T.scol[:, as_] @ sval[as_]

    X = C.minv(np.column_stack((T.Lb.T, T.St.T, T.Theta)))   # m^-1 [L^T, S~^T, Theta] (N,7)
    XL, XS, XT = X[:, 0:3], X[:, 3:6], X[:, 6]
    D = Jp - T.St @ XS
    r2 = Psi - T.St @ XT
    if T.translation:
        A = T.M * np.eye(3) - T.Lb @ XL
        B = -skew(T.c) - T.Lb @ XS
        r1 = T.Phi - T.Lb @ XT
        DiC_r2 = np.linalg.solve(D, np.column_stack((B.T, r2)))   # D^-1 [C, r2], C = B^T
        a = np.linalg.solve(A - B @ DiC_r2[:, :3], r1 - B @ DiC_r2[:, 3])
        omegadot = DiC_r2[:, 3] - DiC_r2[:, :3] @ a
    else:
        a = np.zeros(3)
        omegadot = np.linalg.solve(D, r2)
    epsddot = XT - XL @ a - XS @ omegadot

    gw, sw = g_axes @ omegadot, s @ omegadot
    gdd = np.where(tg, (gval + T.bg) / np.where(tg, C.Yg, 1.0) - gw, np.where(ag, gval, 0.0))
    Odd = np.where(ts, (sval + T.bs) / np.where(ts, C.Iws, 1.0) - sw, np.where(as_, sval, 0.0))
    Gt = np.where(tg, gval, np.where(ag, C.Yg * (gw + gdd) - T.bg, 0.0))
    St = np.where(ts, sval, np.where(as_, C.Iws * (sw + Odd) - T.bs, 0.0))
    none_g, none_s = gmode == NONE, smode == NONE
    Gt[none_g] = 0.0
    St[none_s] = 0.0
    return Accelerations(a, omegadot, epsddot, gdd, Odd, Gt, St)
