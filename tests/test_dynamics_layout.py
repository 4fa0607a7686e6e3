"""State layout and kinematics conventions."""
import numpy as np
import pytest

from fe2flex.dynamics import StateLayout, quaternion_rate, rotation_matrix
from fe2flex.errors import ScenarioError


def test_layout_orders_the_parts_as_documented_and_sizes_them():
    lay = StateLayout(5, 2)
    assert lay.names == ("position", "velocity", "quaternion", "omega", "eps", "eps_dot",
                         "gimbal_angle", "gimbal_rate", "wheel_speed", "work")
    assert lay.size == 3 + 3 + 4 + 3 + 5 + 5 + 2 + 2 + 2 + 1
    assert lay.eps == slice(13, 18)


def test_pack_then_unpack_returns_the_parts_and_defaults_to_identity_attitude():
    lay = StateLayout(2, 1)
    y = lay.pack(omega=[1, 2, 3], eps=[4, 5], wheel_speed=[6])
    u = lay.unpack(y)
    assert u["quaternion"].tolist() == [1, 0, 0, 0]
    assert u["eps"].tolist() == [4, 5] and u["wheel_speed"].tolist() == [6]
    assert lay.unpack(np.stack([y, y]))["omega"].shape == (2, 3)


def test_pack_rejects_a_wrong_length_naming_the_part():
    with pytest.raises(ScenarioError, match="eps: length 3, expected 2"):
        StateLayout(2, 0).pack(eps=[1, 2, 3])


def test_quarter_turn_about_z_maps_body_x_to_inertial_y():
    q = np.array([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    assert np.allclose(rotation_matrix(q) @ [1, 0, 0], [0, 1, 0])


def test_quaternion_rate_is_the_body_rate_kinematics():
    """d/dt A = A omega^ (body rates) for a unit quaternion: checked by a step."""
    rng = np.random.default_rng(0)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w = rng.normal(size=3)
    h = 1e-6
    dA = (rotation_matrix(q + h * quaternion_rate(q, w)) - rotation_matrix(q - h * quaternion_rate(q, w))) / (2 * h)
    A = rotation_matrix(q)
    w_hat = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    assert np.allclose(dA, A @ w_hat, atol=1e-8)


def test_norm_correction_is_radial_so_the_attitude_rate_is_unchanged():
    rng = np.random.default_rng(1)
    q = 1.3 * rng.normal(size=4)
    w = rng.normal(size=3)
    qd = quaternion_rate(q, w)
    tangential = qd - (qd @ q) / (q @ q) * q
    qd0 = 0.5 * np.array([[0, -w[0], -w[1], -w[2]], [w[0], 0, w[2], -w[1]], [w[1], -w[2], 0, w[0]],
                          [w[2], w[1], -w[0], 0]]) @ q
    assert np.allclose(tangential, qd0)   # qd0 is orthogonal to q: it turns q only
    assert (qd @ q) < 0    # |q| > 1 decays


def test_drive_and_loads_of_the_wrong_length_are_errors_naming_them():
    from fe2flex.dynamics import Dynamics, Loads, WheelDrive
    from fe2flex.model import FlexModel
    from dynamics_fixtures import random_wheels
    model = FlexModel.rigid(10.0, np.eye(3)).with_wheels(random_wheels(np.random.default_rng(0), 2))
    y = StateLayout(0, 2).pack()
    bad_drive = WheelDrive(["torque"] * 2, ["torque"] * 2, lambda t, y: (np.zeros(3), np.zeros(2)))
    with pytest.raises(ScenarioError, match="drive inputs"):
        Dynamics(model, bad_drive, backend="numpy").rhs(0.0, y)
    bad_loads = Loads(lambda t, y: (np.zeros(3), np.zeros(2), None))
    with pytest.raises(ScenarioError, match="loads"):
        Dynamics(model, loads=bad_loads).rhs(0.0, y)
    with pytest.raises(ScenarioError, match="3 wheels, but the model has 2"):
        Dynamics(model, WheelDrive(["torque"] * 3, ["torque"] * 3))
