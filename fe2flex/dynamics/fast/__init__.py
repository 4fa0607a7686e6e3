"""The dynamics compiled with numba: the explicit right-hand side (docs/theory.md
§4), the coupled reference (§5) and the per-state diagnostics (§6), under every hypothesis of hypotheses.py, equal to the numpy
reference (terms.py, explicit.py, coupled.py, core.Dynamics.energy/momentum) to
round-off (tests/test_dynamics_numba.py). One module per job:

- model.py: KernelModel, the model's arrays as one named tuple the kernels read by name;
- terms.py: the terms of docs/theory.md §3 at a state, into a Workspace (inertia part, force part);
- solve.py: the accelerations from the terms (explicit and coupled);
- rate.py: the state rate and the power (kinematics.py's own formulas, compiled);
- diagnostics.py: T, V, P, H and the motor torques at a state;
- kernel.py: explicit_kernel / coupled_kernel, and NumbaKernel, the Python side;
- linalg.py: 3x3 helpers;
- jit.py: how they are compiled (cached, without numba's reference counting).

The layouts of the state, the input and the acceleration vectors are read from
layout.starts, inputs.input_starts and solution.acc_starts, the functions the
numpy side uses, compiled.
"""
from .diagnostics import diagnostics_size, sample_diagnostics
from .kernel import NumbaKernel, coupled_kernel, explicit_kernel
from .model import KernelModel, pack_model
from .terms import Workspace, workspace

__all__ = ["NumbaKernel", "explicit_kernel", "coupled_kernel", "sample_diagnostics", "diagnostics_size",
           "KernelModel", "pack_model", "Workspace", "workspace"]
