"""How the kernels are compiled, and the layout functions they share (compiled once).

``kernel`` is numba's njit, cached, and without numba's reference counting
(its runtime's ``_nrt`` option off). The kernels take the model and the
workspace as named tuples of some forty arrays; with reference counting on,
numba increfs every array of every tuple argument when a function is entered
and decrefs it when it returns (an atomic operation each), at each of the dozen
calls that make one evaluation: that measured 4 us of a 7 us evaluation on a
rigid hub with four VSCMGs (benchmarks/bench_rhs.py --baseline). Without it a
kernel may not allocate an array (numba refuses to compile one that does, so
this cannot be got wrong silently): scratch lives in the Workspace (terms.py),
small vectors in scalars. The arrays a kernel sees are owned by its caller
(Python, or a reference-counted numba function) for the whole call.

A function that allocates (a workspace, the coupled route's LU) is decorated
``allocating``: numba's runtime on, said explicitly. A kernel may call it as long
as it returns no new array to the kernel, and only because the option is
explicit: numba compiles a callee that does not set ``_nrt`` with its first
caller's setting (CPUTargetOptions.finalize, ``inherit_if_not_set("nrt")``),
so a plain njit allocating function first compiled from a kernel fails to
compile, and one compiled first from Python works: which one happened would
depend on the order of calls and on what numba's cache held.

Inlining: a kernel passes the model and workspace tuples by value, every array
of them (some fifty arrays, ~450 machine words) copied at each call that LLVM
does not inline, and it inlines few of them. The functions that make up one
evaluation (evaluate_terms and its parts, explicit_solve, state_rate, power,
energy_momentum) are therefore ``inline="always"`` (numba inlines them in its
own IR), so that the right-hand side (kernel.explicit_kernel) and the per-sample
diagnostics are one function each: measured on the rigid hub with four VSCMGs of
benchmarks/bench_peers.py, the loop 1.47x and the diagnostics 1.7x faster, the
first compile 59 s instead of 39 (one process, empty cache). modal_sums is not:
it is fastmath (its dot products vectorise), and numba's inlining would compile
it with its caller's flags. Neither are the loop's functions (step_loop.py): the
right-hand side inlined at each of their call sites took 712 s to compile.

Every kernel states numpy's error model (a division by zero gives inf or NaN,
which the loop's non-finite checks then stop on, rather than ZeroDivisionError
out of compiled code): a compiled function that does not state it is compiled
with its first caller's, as for ``_nrt`` below, so one kernel could raise in
one process and not in another (seen with stiff_flow.oscillator_pair).

``_nrt`` is a private numba option (numba's own tests and its CUDA target use
it; it is not in the documented njit options): tested with numba 0.68.1, the
lower bound pyproject.toml pins. Should a numba release drop it, njit raises
KeyError ("Unrecognized options") at the first compile; should it accept and
ignore it, a kernel that allocates would compile: tests/test_dynamics_numba.py
checks both (a kernel runs; an allocating function under KERNEL_OPTIONS is
refused).
"""
from __future__ import annotations

from numba import njit

from . import cache

from ..inputs import input_starts
from ..layout import starts
from ..solution import acc_starts


#: numba's cache for this state of the sources (cache.py), before the first decorator below
CACHE_DIR = cache.configure()

#: the njit options of every kernel: cached, no reference counting (module docstring)
KERNEL_OPTIONS = dict(cache=True, _nrt=False, error_model="numpy")


def kernel(fn=None, **options):
    """njit with KERNEL_OPTIONS, ``options`` added or overriding (e.g. inline,
    fastmath): the decorator of every non-allocating kernel (module docstring)."""
    deco = njit(**{**KERNEL_OPTIONS, **options})
    return deco if fn is None else deco(fn)


#: the njit options of a function that allocates (module docstring)
ALLOCATING_OPTIONS = dict(cache=True, _nrt=True, error_model="numpy")


def allocating(fn=None, **options):
    """njit with ALLOCATING_OPTIONS, ``options`` added or overriding: a compiled
    function that allocates, callable from kernels (module docstring)."""
    deco = njit(**{**ALLOCATING_OPTIONS, **options})
    return deco if fn is None else deco(fn)


#: layout.starts, solution.acc_starts, inputs.input_starts compiled: the layouts
#: are written once, for the numpy and the numba paths
state_starts = kernel(starts)
accel_starts = kernel(acc_starts)
inputs_starts = kernel(input_starts)
