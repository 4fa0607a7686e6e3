"""The compiled right-hand sides, and the Python object that holds a model's
packed arrays and calls them (what Dynamics uses on the numba backend)."""
from __future__ import annotations

import numpy as np

from ...errors import ScenarioError
from ..inputs import input_starts
from ..solution import ACC_EPS, acc_starts
from .diagnostics import diagnostics_size, sample_diagnostics
from .jit import allocating, kernel
from .model import pack_model
from .rate import state_rate
from .solve import coupled_solve, explicit_solve
from .terms import evaluate_terms, workspace


@kernel
def explicit_kernel(y, u, m, w, ydot, acc):
    """Fill ydot (the state rate, layout.py) and acc (solution.acc_starts) at the
    state y with the inputs u (inputs.input_starts): the terms (docs/theory.md
    §3), the explicit solution (§4), the kinematics and the power (§6). m:
    KernelModel; w: its Workspace (scratch, overwritten)."""
    evaluate_terms(y, u, m, w)
    explicit_solve(m, w, u, acc)
    state_rate(y, u, m, acc, w.R, ydot)


@allocating
def coupled_kernel(y, u, m, w, ydot, acc):
    """As explicit_kernel, by the reference route of docs/theory.md §5 (it
    allocates: not a kernel of jit.py's kind)."""
    evaluate_terms(y, u, m, w)
    coupled_solve(m, w, u, acc)
    state_rate(y, u, m, acc, w.R, ydot)


class NumbaKernel:
    """The packed model (model.KernelModel) and a workspace of a Dynamics, under
    any hypothesis and either formulation, with its rhs, accelerations and
    per-state diagnostics called from Python."""

    def __init__(self, dyn):
        self.dyn = dyn
        self.model = pack_model(dyn)
        self.work = workspace(self.model)
        self.size = dyn.layout.size
        self.N, self.K, self.Nf = self.model.N, self.model.K, dyn.layout.N
        self.nacc = acc_starts(self.N, self.K)[-1]
        self.nu = input_starts(self.K, self.Nf)[-1]
        self.kernel = explicit_kernel if dyn.formulation == "explicit" else coupled_kernel
        free = dyn.drive.inputs is None and dyn.loads.func is None
        self.u_free = np.zeros(self.nu) if free else None

    def inputs(self, t, y) -> np.ndarray:
        """u at (t, y) from the drive and the loads (one fresh float array: the
        kernel then always sees one type, and a length checked once here)."""
        if self.u_free is not None:
            return self.u_free
        u = np.concatenate(self.dyn._inputs(t, y), dtype=float)
        if u.shape[0] != self.nu:
            raise ScenarioError(f"inputs: {u.shape[0]} values from the drive and loads, expected {self.nu} "
                                f"(K gimbal, K spin, f 3, g 3, Q N)")
        return u

    def _eval(self, t, y):
        ydot = np.empty(self.size)
        acc = np.empty(self.nacc)
        self.kernel(y, self.inputs(t, y), self.model, self.work, ydot, acc)
        return ydot, acc

    def rhs(self, t, y):
        return self._eval(t, np.asarray(y, dtype=float))[0]

    def accelerations(self, t, y) -> dict:
        _, acc = self._eval(t, np.asarray(y, dtype=float))
        N, K = self.N, self.K
        eps = np.zeros(self.Nf)
        eps[:N] = acc[ACC_EPS:ACC_EPS + N]
        o = acc_starts(N, K)
        return dict(a=acc[0:3], omegadot=acc[3:6], epsddot=eps, gammaddot=acc[o[0]:o[1]],
                    Omegadot=acc[o[1]:o[2]], gimbal_torque=acc[o[2]:o[3]], spin_torque=acc[o[3]:o[4]])

    def diagnostics(self, t, y) -> np.ndarray:
        """fast.diagnostics.sample_diagnostics at (t, y): T, V, P, H, torques."""
        y = np.ascontiguousarray(y, dtype=float)
        out = np.empty(diagnostics_size(self.K))
        sample_diagnostics(y, self.inputs(t, y), self.model, self.work, np.empty(self.nacc), out)
        return out


__all__ = ["NumbaKernel", "explicit_kernel", "coupled_kernel", "explicit_solve"]
