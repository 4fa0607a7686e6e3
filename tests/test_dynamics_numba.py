"""The compiled paths (fast.py) equal the numpy references (terms.py + explicit.py,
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
       hypotheses=st.sampled_from(["full", "rigid", "no-translation"]),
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


def test_auto_backend_picks_numba_for_the_full_model_and_numpy_for_the_linear_ones():
    model = random_model(np.random.default_rng(0), 2, 1)
    assert Dynamics(model).backend == "numba"
    assert Dynamics(model, formulation="coupled").backend == "numba"
    assert Dynamics(model, hypotheses="singh").backend == "numpy"


def test_compiled_rhs_is_callable_from_a_numba_loop_and_equals_rhs():
    from numba import njit
    rng = np.random.default_rng(3)
    model = random_model(rng, 4, 2)
    dyn = Dynamics(model, backend="numba")
    kernel, args, nacc = dyn.compiled_rhs()

    @njit
    def twice(y, u, args, out):
        acc = np.empty(nacc)
        kernel(y, u, *args, out, acc)
        kernel(y, u, *args, out, acc)

    y = random_state(rng, dyn.layout)
    out = np.empty(dyn.layout.size)
    twice(y, np.zeros(2 * 2 + 6 + 4), args, out)
    assert np.allclose(out, Dynamics(model, backend="numpy").rhs(0.0, y), rtol=1e-12, atol=1e-12)
    assert Dynamics(model, backend="numpy").compiled_rhs() is None
