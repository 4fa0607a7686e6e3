"""The dispersions of a sweep against their definitions (docs/theory.md §2.1,
§2.6; fe2flex/sweep/dispersions.py): a density scale equals the point-mass
model of the scaled masses, the inertia scale keeps the centre of mass, the
frequency scale keeps the damping ratios and the validator's frequency rule,
the misalignment is scipy's rotation; and the samplers' defining properties."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from scipy.stats import truncnorm

from fe2flex.formats.schema import model_arrays
from fe2flex.model import WheelCluster
from fe2flex.physics_checks import physics_problems
from fe2flex.sweep.dispersions import dispersed_model, model_problems, rotation
from fe2flex.sweep.paths import Parameter
from fe2flex.sweep.sampling import Distribution, full_grid, latin_hypercube, monte_carlo
from model_factory import model_of_points, point_cloud_model

SEEDS = st.integers(0, 2 ** 32 - 1)
FIELDS = ("mass", "first_moment", "inertia", "frequency", "modal_mass", "modal_stiffness", "modal_damping",
          "L", "S", "G", "P", "H")


def P(group, key, index=None, wheel=None, kind="scale"):
    w = "" if wheel is None else f"[{wheel}]"
    i = "" if index is None else f"[{index}]"
    return Parameter(f"{group}{w}.{key}{i}", group, key, index, wheel, kind, "1")


def cloud(seed, N=3, K=2):
    """(point masses, positions, mode fields, frequencies, wheels) of a random cloud."""
    rng = np.random.default_rng(seed)
    n = 12
    m, r, phi, f = rng.uniform(0.5, 2.0, n), rng.normal(size=(n, 3)), rng.normal(size=(N, n, 3)), \
        np.sort(rng.uniform(0.1, 5.0, N))
    wheels = point_cloud_model(rng, N=1, K=K).wheels
    return m, r, phi, f, wheels


def assert_models_close(a, b, rtol=1e-12):
    for k in FIELDS:
        x, y = np.asarray(getattr(a, k)), np.asarray(getattr(b, k))
        assert np.allclose(x, y, rtol=rtol, atol=rtol * max(np.max(np.abs(y)), 1e-300)), k


@settings(max_examples=25, deadline=None)
@given(seed=SEEDS, s=st.floats(0.2, 5.0))
def test_a_density_scale_is_the_point_mass_model_of_the_scaled_masses(seed, s):
    m, r, phi, f, wheels = cloud(seed)
    base = model_of_points(m, r, phi, f, 0.02, WheelCluster.empty()).with_wheels(wheels)
    # the same cloud with s times the masses: every invariant a sum over m; k = (2 pi f)^2 m kept,
    # so f becomes f / sqrt(s); the damping ratio 0.02 kept
    want = model_of_points(s * m, r, phi, f / np.sqrt(s), 0.02, WheelCluster.empty()).with_wheels(wheels)
    got = dispersed_model(base, [P("structure", "mass")], [s])
    assert_models_close(got, want)
    assert np.allclose(got.without_wheels().centre_of_mass, base.without_wheels().centre_of_mass, rtol=1e-12)
    assert np.allclose(got.damping_ratio, 0.02, rtol=1e-12)
    assert got.wheels is base.wheels
    assert physics_problems(model_arrays(got)) == []


@settings(max_examples=25, deadline=None)
@given(seed=SEEDS, s=st.lists(st.floats(0.5, 1.5), min_size=3, max_size=3))
def test_the_inertia_scale_acts_on_the_structures_inertia_about_its_own_centre_of_mass(seed, s):
    m, r, phi, f, wheels = cloud(seed)
    st_ = model_of_points(m, r, phi, f, 0.02, WheelCluster.empty())
    base = st_.with_wheels(wheels)
    got = dispersed_model(base, [P("structure", "inertia", a) for a in range(3)], s)
    Jc, Jc2 = st_.inertia_about_com, got.without_wheels().inertia_about_com
    assert np.allclose(Jc2, np.sqrt(np.outer(s, s)) * Jc, rtol=1e-12, atol=1e-12 * np.abs(Jc).max())
    for k in FIELDS:
        if k != "inertia":
            assert np.array_equal(getattr(got, k), getattr(base, k)), k
    # one factor on every axis: the whole tensor about the centre of mass scales
    one = dispersed_model(base, [P("structure", "inertia", a) for a in range(3)], [s[0]] * 3)
    assert np.allclose(one.without_wheels().inertia_about_com, s[0] * Jc, rtol=1e-12, atol=1e-12 * np.abs(Jc).max())


@settings(max_examples=25, deadline=None)
@given(seed=SEEDS, s=st.lists(st.floats(0.5, 2.0), min_size=3, max_size=3), z=st.floats(0.0, 0.3))
def test_the_frequency_scale_keeps_the_damping_ratios_and_the_validators_frequency_rule(seed, s, z):
    m, r, phi, f, wheels = cloud(seed)
    base = model_of_points(m, r, phi, f, 0.02, WheelCluster.empty()).with_wheels(wheels)
    got = dispersed_model(base, [P("modes", "frequency", i) for i in range(3)], s)
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(got.modal_mass, got.modal_stiffness)).real)
    assert np.allclose(np.sqrt(w2) / (2 * np.pi), np.sort(np.array(s) * f), rtol=1e-12)
    assert np.allclose(got.frequency, np.array(s) * f, rtol=1e-15)
    assert np.allclose(got.damping_ratio, base.damping_ratio, rtol=1e-12)
    assert physics_problems(model_arrays(got)) == []
    damped = dispersed_model(got, [P("modes", "damping_ratio", 1, kind="value")], [z])
    assert np.isclose(damped.damping_ratio[1], z, rtol=1e-12, atol=1e-15)
    assert np.array_equal(np.delete(damped.damping_ratio, 1), np.delete(got.damping_ratio, 1))


@settings(max_examples=50, deadline=None)
@given(theta=st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3))
def test_the_misalignment_rotation_is_scipys_rotation_vector(theta):
    R = Rotation.from_rotvec(theta).as_matrix()
    assert np.allclose(rotation(theta), R, rtol=0, atol=2e-16 * 8)


@settings(max_examples=25, deadline=None)
@given(seed=SEEDS, theta=st.lists(st.floats(-0.1, 0.1), min_size=3, max_size=3))
def test_a_misaligned_wheel_turns_its_gimbal_and_spin_axes_together(seed, theta):
    base = point_cloud_model(np.random.default_rng(seed), N=2, K=3)
    params = [P("wheels", "misalignment", a, wheel=1, kind="value") for a in range(3)]
    got = dispersed_model(base, params, theta)
    R = Rotation.from_rotvec(theta).as_matrix()
    w0, w1 = base.wheels, got.wheels
    assert np.allclose(w1.spin_axis[1], R @ w0.spin_axis[1], atol=1e-15)
    assert np.allclose(w1.gimbal_axis[1], R @ w0.gimbal_axis[1], atol=1e-15)
    assert abs(w1.spin_axis[1] @ w1.gimbal_axis[1]) < 1e-15
    for j in (0, 2):
        assert np.array_equal(w1.spin_axis[j], w0.spin_axis[j])
    assert np.array_equal(w1.position, w0.position) and np.array_equal(got.inertia, base.inertia)


# -- the dispersions against the transformation rules of docs/theory.md §2.6 -------------------
# Each dispersion is defined on what does not depend on the frame or the modes' normalisation
# (the structure's density, its inertia about its own centre of mass, each mode's frequency and
# damping ratio, a rotation of a wheel's axes), so dispersing then moving the origin, turning the
# axes or rescaling the modes equals doing it the other way round.
def model_parameters(N, K, axes_alike=False):
    inertia = [P("structure", "inertia", a) for a in range(3)]
    return ([P("structure", "mass")] + inertia + [P("modes", "frequency", i) for i in range(N)]
            + [P("modes", "damping_ratio", i, kind="value") for i in range(N)]
            + [P("wheels", "misalignment", a, wheel=j, kind="value") for j in range(K) for a in range(3)])


def model_values(rng, N, K, axes_alike=False):
    inertia = np.full(3, rng.uniform(0.7, 1.3)) if axes_alike else rng.uniform(0.9, 1.1, 3)
    return np.concatenate(([rng.uniform(0.5, 2.0)], inertia, rng.uniform(0.7, 1.4, N), rng.uniform(0.0, 0.2, N),
                           rng.normal(scale=0.05, size=3 * K)))


def assert_same_spacecraft(a, b, rtol=1e-11):
    assert_models_close(a, b, rtol)
    for k in ("position", "gimbal_axis", "spin_axis"):
        assert np.allclose(getattr(a.wheels, k), getattr(b.wheels, k), rtol=0, atol=1e-13), k


@settings(max_examples=30, deadline=None)
@given(seed=SEEDS, d=st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3))
def test_every_model_dispersion_commutes_with_moving_the_origin(seed, d):
    rng = np.random.default_rng(seed)
    base = point_cloud_model(rng, N=3, K=2)
    params, v = model_parameters(3, 2), model_values(rng, 3, 2)
    assert_same_spacecraft(dispersed_model(base.translated(d), params, v), dispersed_model(base, params, v).translated(d))


@settings(max_examples=30, deadline=None)
@given(seed=SEEDS)
def test_the_dispersions_commute_with_turning_the_axes_a_misalignment_turning_as_a_vector(seed):
    rng = np.random.default_rng(seed)
    base = point_cloud_model(rng, N=3, K=2)
    R = Rotation.random(random_state=seed).as_matrix()
    # one inertia factor on every axis (a factor per body axis names the axes); the rotation vector
    # of a misalignment has components in body axes: it turns as a vector, theta' = R theta
    params, v = model_parameters(3, 2), model_values(rng, 3, 2, axes_alike=True)
    v_turned = v.copy()
    v_turned[-6:] = (np.asarray(v[-6:]).reshape(2, 3) @ R.T).reshape(-1)
    assert_same_spacecraft(dispersed_model(base.rotated(R), params, v_turned),
                           dispersed_model(base, params, v).rotated(R))


@settings(max_examples=30, deadline=None)
@given(seed=SEEDS, a=st.lists(st.floats(0.2, 5.0) | st.floats(-5.0, -0.2), min_size=3, max_size=3))
def test_the_dispersions_do_not_depend_on_how_the_modes_are_normalised(seed, a):
    rng = np.random.default_rng(seed)
    base = point_cloud_model(rng, N=3, K=2)
    params, v = model_parameters(3, 2), model_values(rng, 3, 2)
    assert_same_spacecraft(dispersed_model(base.scaled_modes(a), params, v),
                           dispersed_model(base, params, v).scaled_modes(a))


def test_an_inertia_against_the_triangle_inequality_is_named():
    base = point_cloud_model(np.random.default_rng(1), N=2, K=0)
    assert model_problems(base) == []
    # J_xx and J_yy shrunk a thousandfold: the principal moments of D J_c D break w0 + w1 >= w2
    bad = dispersed_model(base, [P("structure", "inertia", a) for a in range(3)], [1e-3, 1e-3, 1.0])
    e = np.linalg.eigvalsh(bad.inertia_about_com)
    assert e[0] + e[1] < e[2]
    assert any("violate the triangle inequality" in p for p in model_problems(bad))


# -- samplers -------------------------------------------------------------------------------
@settings(max_examples=25, deadline=None)
@given(seed=SEEDS, n=st.integers(1, 200))
def test_a_latin_hypercube_puts_one_sample_in_each_stratum_of_every_parameter(seed, n):
    d = [Distribution("uniform", low=0.0, high=1.0), Distribution("normal", mean=2.0, sigma=3.0)]
    x = latin_hypercube(d, n, seed)
    assert sorted(np.floor(x[:, 0] * n).astype(int)) == list(range(n))
    from scipy.special import ndtr
    assert sorted(np.floor(ndtr((x[:, 1] - 2.0) / 3.0) * n).astype(int)) == list(range(n))


def test_truncated_normal_draws_stay_in_bounds_with_the_truncated_mean_and_spread():
    d = Distribution("truncated-normal", mean=1.0, sigma=0.5, low=0.8, high=2.0)
    x = latin_hypercube([d], 20000, 3)[:, 0]
    assert x.min() >= 0.8 and x.max() <= 2.0
    ref = truncnorm((0.8 - 1.0) / 0.5, (2.0 - 1.0) / 0.5, loc=1.0, scale=0.5)
    # a Latin hypercube's mean of a monotone quantile converges far faster than 1/sqrt(n)
    assert abs(x.mean() - ref.mean()) < 1e-4 * ref.std()
    assert abs(x.std() - ref.std()) < 1e-3 * ref.std()


def test_monte_carlo_normal_draws_have_the_mean_and_sigma_within_five_standard_errors():
    n = 20000
    x = monte_carlo([Distribution("normal", mean=-1.0, sigma=0.2)], n, 11)[:, 0]
    assert abs(x.mean() + 1.0) < 5 * 0.2 / np.sqrt(n)
    assert abs(x.std() - 0.2) < 5 * 0.2 / np.sqrt(2 * n)


def test_each_parameter_has_its_own_stream_so_adding_one_leaves_the_others_alone():
    a = [Distribution("uniform", low=0, high=1), Distribution("normal", mean=0, sigma=1)]
    b = a + [Distribution("list", values=(1.0, 2.0, 3.0))]
    xa, xb = monte_carlo(a, 50, 7), monte_carlo(b, 50, 7)
    assert np.array_equal(xa, xb[:, :2]) and set(xb[:, 2]) == {1.0, 2.0, 3.0}
    assert np.array_equal(monte_carlo(a, 50, 7), xa) and not np.array_equal(monte_carlo(a, 50, 8), xa)


def test_integers_and_grids_take_exactly_their_levels():
    x = monte_carlo([Distribution("integers", low=3, high=5)], 300, 1)[:, 0]
    assert set(x) == {3.0, 4.0, 5.0}
    g = full_grid([Distribution("grid", low=0.0, high=1.0, count=3), Distribution("list", values=(7.0, 8.0))])
    assert g.tolist() == [[0.0, 7.0], [0.0, 8.0], [0.5, 7.0], [0.5, 8.0], [1.0, 7.0], [1.0, 8.0]]


@pytest.mark.parametrize("kind", ["normal", "uniform", "truncated-normal"])
def test_the_same_seed_gives_the_same_samples_bit_for_bit(kind):
    d = Distribution(kind, mean=0.0, sigma=1.0, low=-1.0, high=1.0)
    d = Distribution(kind, **{k: getattr(d, k) for k in Distribution.KEYS[kind]})
    assert np.array_equal(monte_carlo([d], 100, 42), monte_carlo([d], 100, 42))
    assert np.array_equal(latin_hypercube([d], 100, 42), latin_hypercube([d], 100, 42))
