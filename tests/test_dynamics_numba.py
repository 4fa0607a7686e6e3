"""The compiled paths (fe2flex.dynamics.fast) equal the numpy references (terms.py + explicit.py,
coupled.py) to round-off, for every model shape, drive and hypothesis they serve."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynamics_fixtures import random_model, random_state
from fe2flex.dynamics import Dynamics, Loads, WheelDrive, numba_available

pytestmark = pytest.mark.skipif(not numba_available(), reason="numba not installed")


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), N=st.integers(0, 9), K=st.integers(0, 4), diagonal=st.booleans(),
       hypotheses=st.sampled_from(["full", "rigid", "no-translation", "singh", "larson-likins", "di-gennaro"]),
       formulation=st.sampled_from(["explicit", "coupled"]))
def test_numba_rhs_equals_the_numpy_reference(seed, N, K, diagonal, hypotheses, formulation):
    rng = np.random.default_rng(seed)
    model = random_model(rng, N, K, diagonal_mass=diagonal)
    modes = ("torque", "acceleration")
    drive = WheelDrive([modes[i] for i in rng.integers(0, 2, K)], [modes[i] for i in rng.integers(0, 2, K)],
                       lambda t, y, v=rng.normal(size=(2, K)): (v[0], v[1]))
    loads = Loads.constant(rng.normal(size=3), rng.normal(size=3), rng.normal(size=N))
    ref = Dynamics(model, drive, loads, hypotheses=hypotheses, formulation=formulation, backend="numpy")
    fast = Dynamics(model, drive, loads, hypotheses=hypotheses, formulation=formulation, backend="numba")
    assert fast.backend == "numba"
    y = random_state(rng, ref.layout)
    a, b = ref.rhs(0.0, y), fast.rhs(0.0, y)
    assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.max(np.abs(a)))
    A, B = ref.accelerations(0.0, y), fast.accelerations(0.0, y)
    for key in A:
        assert np.allclose(A[key], B[key], rtol=1e-12, atol=1e-12 * max(np.max(np.abs(A[key]), initial=0), 1)), key


def test_auto_backend_picks_numba_for_every_hypothesis_and_formulation():
    model = random_model(np.random.default_rng(0), 2, 1)
    assert Dynamics(model).backend == "numba"
    assert Dynamics(model, formulation="coupled").backend == "numba"
    assert Dynamics(model, hypotheses="singh").backend == "numba"
    assert Dynamics(model, backend="numpy").backend == "numpy"


def test_compiled_rhs_is_callable_from_a_numba_loop_and_equals_rhs():
    from numba import njit
    rng = np.random.default_rng(3)
    model = random_model(rng, 4, 2)
    dyn = Dynamics(model, backend="numba")
    kernel, kmodel, nacc = dyn.compiled_rhs()
    from fe2flex.dynamics.fast import workspace

    @njit
    def twice(y, u, kmodel, out):
        acc = np.empty(nacc)
        work = workspace(kmodel)
        kernel(y, u, kmodel, work, out, acc)
        kernel(y, u, kmodel, work, out, acc)

    y = random_state(rng, dyn.layout)
    out = np.empty(dyn.layout.size)
    twice(y, np.zeros(2 * 2 + 6 + 4), kmodel, out)
    assert np.allclose(out, Dynamics(model, backend="numpy").rhs(0.0, y), rtol=1e-12, atol=1e-12)
    assert Dynamics(model, backend="numpy").compiled_rhs() is None


def _relative_close(a, b, rtol=1e-12):
    """|a - b| <= rtol |b| componentwise, with the vector's own scale as the floor
    (a component that cancels to ~0 is judged against the size of the whole)."""
    a, b = np.atleast_1d(a), np.atleast_1d(b)
    return np.all(np.abs(a - b) <= rtol * np.maximum(np.abs(b), np.max(np.abs(b), initial=0.0)))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), N=st.integers(0, 9), K=st.integers(0, 4), diagonal=st.booleans(),
       hypotheses=st.sampled_from(["full", "rigid", "no-translation", "singh", "larson-likins", "di-gennaro"]),
       drive=st.sampled_from(["torque", "acceleration", "mixed"]))
def test_compiled_energy_momenta_and_torques_equal_the_mass_matrix_reference_to_1e_12(seed, N, K, diagonal,
                                                                                      hypotheses, drive):
    """T = 1/2 u^T M u, V, P = A p, H = A h + R x P and the motor torques (docs/theory.md
    §6) from the terms the right-hand side assembles, against the numpy
    reference that builds the full mass matrix (Dynamics.energy, .momentum,
    .accelerations)."""
    rng = np.random.default_rng(seed)
    model = random_model(rng, N, K, diagonal_mass=diagonal)
    modes = ("torque", "acceleration")
    pick = {"torque": lambda: [0] * K, "acceleration": lambda: [1] * K, "mixed": lambda: rng.integers(0, 2, K)}
    drv = WheelDrive([modes[i] for i in pick[drive]()], [modes[i] for i in pick[drive]()],
                     lambda t, y, v=rng.normal(size=(2, K)): (v[0], v[1]))
    loads = Loads.constant(rng.normal(size=3), rng.normal(size=3), rng.normal(size=N))
    ref = Dynamics(model, drv, loads, hypotheses=hypotheses, backend="numpy")
    fast = Dynamics(model, drv, loads, hypotheses=hypotheses, backend="numba")
    y = random_state(rng, ref.layout)
    d = fast.kernel.diagnostics(0.3, y)
    T, V = ref.energy(y)
    P, H = ref.momentum(y)
    acc = ref.accelerations(0.3, y)
    assert _relative_close(d[0], T) and _relative_close(d[1], V if N else 0.0), (d[:2], T, V)
    assert _relative_close(d[2:5], P) and _relative_close(d[5:8], H), (d[2:8], P, H)
    assert _relative_close(d[8:8 + K], acc["gimbal_torque"]) and _relative_close(d[8 + K:], acc["spin_torque"])
    assert T > 0


def test_kernels_compile_without_reference_counting_and_refuse_to_allocate():
    """fast/jit.py relies on numba's private ``_nrt`` option: a kernel compiled
    with it runs (the option is still known), and a function that allocates is
    refused under it (the option still turns the runtime off); either failing
    means jit.py's reasoning no longer holds for this numba."""
    from numba import njit
    from numba.core.errors import TypingError

    from fe2flex.dynamics.fast import jit
    from fe2flex.dynamics.fast.kernel import explicit_kernel

    assert explicit_kernel.targetoptions["_nrt"] is False
    options = {**jit.KERNEL_OPTIONS, "cache": False}

    @njit(**options)
    def fill(x):
        for i in range(x.shape[0]):
            x[i] = 2.0 * i

    x = np.empty(3)
    fill(x)
    assert list(x) == [0.0, 2.0, 4.0]

    def allocates(n):
        return np.zeros(n)

    assert list(njit(cache=False)(allocates)(2)) == [0.0, 0.0]     # with the runtime: fine
    with pytest.raises(TypingError):
        njit(**options)(allocates)(2)


def test_an_allocating_function_compiles_from_a_kernel_only_with_the_runtime_said_explicitly():
    """numba compiles a callee that does not set _nrt with its first caller's
    setting (fast/jit.py): an allocating function first compiled from a kernel
    must be ``allocating`` (runtime on, explicitly), or it fails to compile;
    and every compiled function of the simulation path says which it is."""
    from numba import njit
    from numba.core.errors import TypingError
    from numba.core.registry import CPUDispatcher

    import fe2flex.dynamics.fast as fast
    from fe2flex.dynamics.fast import diagnostics, jit, kernel, linalg, rate, solve, terms
    from fe2flex.simulation import compiled, compiled_inputs, dop853, lawson, step_loop

    def make(options):
        @njit(**{**options, "cache": False})
        def scratch_sum(n):
            return np.ones(n).sum()

        @njit(**{**jit.KERNEL_OPTIONS, "cache": False})
        def caller(n):
            return scratch_sum(n)
        return caller

    assert make(jit.ALLOCATING_OPTIONS)(3) == 3.0
    with pytest.raises(TypingError):
        make({})(3)
    modules = (fast, diagnostics, jit, kernel, linalg, rate, solve, terms, compiled, compiled_inputs, dop853, lawson,
               step_loop)
    dispatchers = {id(f): f for mod in modules for f in vars(mod).values() if isinstance(f, CPUDispatcher)}
    assert len(dispatchers) > 20
    unsaid = [f.py_func.__qualname__ for f in dispatchers.values() if "_nrt" not in f.targetoptions]
    assert not unsaid, unsaid
    # and the error model, inherited the same way (jit.py): numpy's everywhere
    other = [f.py_func.__qualname__ for f in dispatchers.values() if f.targetoptions.get("error_model") != "numpy"]
    assert not other, other
