"""Attitude control laws on arrays: quaternion-feedback PD/PID (Wie, Weiss &
Arapostathis 1989) to a fixed target or along a reference, and the gains from a
natural frequency and damping ratio on the rigid inertia.

Conventions: quaternions scalar first [w, x, y, z], body to inertial
(docs/theory.md §3.6); the error quaternion of the body against the reference is
q_e = q_r* ⊗ q (the rotation from the reference frame to the body frame), its
vector part in body axes; omega in body axes, rad/s; torques on the body in body
axes, N m.

The law (Wie, Weiss & Arapostathis 1989, "Quaternion feedback regulator for
spacecraft eigenaxis rotations", JGCD 12(3), their controllers of the form
u = -K q_e - C omega_e with K = k J and C = c J, which turns the body about the
error's eigenaxis, plus the gyroscopic decoupling omega x (J omega + h)):

    tau = -K sign(q_e0) q_e,vec - C omega_e - Ki integral(q_e,vec) dt
          + omega x (J omega + h) + J (A_e omegadot_r - omega x A_e omega_r)

with omega_e = omega - A_e omega_r (A_e = A(q_e)^T maps reference axes to body
axes). sign(q_e0) takes the shorter way round. For small errors q_e,vec = theta/2
and J theta'' + C theta' + K theta / 2 = 0: with K = k J, C = c J every axis is
theta'' + c theta' + (k / 2) theta = 0, so k = 2 omega_n^2 and c = 2 zeta omega_n.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..dynamics.kinematics import quaternion_conjugate, quaternion_product, rotation_matrix
from ..dynamics.terms import cross
from ..errors import ParameterError


def rigid_inertia(model, gimbal_angle=None) -> np.ndarray:
    """The inertia the rigid rotation of ``model`` (FlexModel) sees, kg m^2: J
    plus the wheel assemblies' own inertia at ``gimbal_angle`` (K,) rad (0 by
    default), about the centre of mass (the translation of O eliminated: the
    Schur complement J_T - c^T c^ / M of docs/theory.md §4.2 with N = 0)."""
    K = model.n_wheels
    gamma = np.zeros(K) if gimbal_angle is None else np.asarray(gimbal_angle, dtype=float)
    J = model.inertia + (model.wheels.assembly_inertia(gamma) if K else 0.0)
    c = model.first_moment
    return J - (np.dot(c, c) * np.eye(3) - np.outer(c, c)) / model.mass


def error_quaternion(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """q_e = q_r* ⊗ q (unit), with q_e0 >= 0 (the shorter rotation)."""
    qe = quaternion_product(quaternion_conjugate(np.asarray(q_ref, float)), np.asarray(q, float))
    qe = qe / np.linalg.norm(qe)
    return qe if qe[0] >= 0 else -qe


def pd_gains(inertia, natural_frequency: float, damping: float) -> tuple[np.ndarray, np.ndarray]:
    """(K, C) = (2 omega_n^2 J, 2 zeta omega_n J): the quaternion-feedback gains
    whose small-angle closed loop is theta'' + 2 zeta omega_n theta' + omega_n^2 theta
    = 0 on every axis (module docstring). natural_frequency omega_n in rad/s."""
    if not natural_frequency > 0:
        raise ParameterError("natural_frequency", f"{natural_frequency}: must be positive (rad/s)")
    if not damping >= 0:
        raise ParameterError("damping", f"{damping}: must not be negative")
    J = np.asarray(inertia, dtype=float)
    return 2.0 * natural_frequency ** 2 * J, 2.0 * damping * natural_frequency * J


@dataclass
class QuaternionFeedback:
    """tau = QuaternionFeedback(...).torque(...): the law of the module docstring.

    K, C (3,3) N m and N m s gains (K multiplies q_e,vec = theta/2); Ki (3,3)
    N m/s on the integral of q_e,vec (PID; zero: PD); inertia (3,3) kg m^2 for
    the feed-forward and gyroscopic terms (None: neither); gyroscopic: add
    omega x (J omega + h)."""

    K: np.ndarray
    C: np.ndarray
    Ki: np.ndarray | None = None
    inertia: np.ndarray | None = None
    gyroscopic: bool = True
    integral: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def from_bandwidth(cls, inertia, natural_frequency: float, damping: float = 0.7,
                       integral_frequency: float = 0.0, **kw) -> "QuaternionFeedback":
        """Gains from the rigid inertia (rigid_inertia), omega_n (rad/s) and zeta
        (pd_gains); with integral_frequency w_i > 0 a PID whose integral term
        Ki = w_i K (its zero at s = w_i, below omega_n for little overshoot)."""
        K, C = pd_gains(inertia, natural_frequency, damping)
        Ki = integral_frequency * K if integral_frequency > 0 else None
        return cls(K=K, C=C, Ki=Ki, inertia=np.asarray(inertia, dtype=float), **kw)

    def reset(self) -> None:
        self.integral = np.zeros(3)

    def torque(self, q, omega, q_ref, omega_ref=(0.0, 0.0, 0.0), omegadot_ref=(0.0, 0.0, 0.0),
               h=(0.0, 0.0, 0.0), dt: float = 0.0) -> np.ndarray:
        """Commanded torque on the body (3,) N m at attitude q, rate omega (rad/s,
        body) against the reference q_ref, omega_ref, omegadot_ref (reference
        axes, rad/s, rad/s^2); h (3,) N m s the wheels' momentum (gyroscopic
        term); dt s the time since the last call (integrates the PID term)."""
        omega = np.asarray(omega, dtype=float)
        qe = error_quaternion(q, q_ref)
        Ae = rotation_matrix(qe).T                      # reference axes -> body axes
        wr = Ae @ np.asarray(omega_ref, dtype=float)
        we = omega - wr
        tau = -self.K @ qe[1:] - self.C @ we
        if self.Ki is not None:
            self.integral = self.integral + qe[1:] * dt
            tau = tau - self.Ki @ self.integral
        if self.inertia is not None:
            J = self.inertia
            tau = tau + J @ (Ae @ np.asarray(omegadot_ref, dtype=float) - cross(omega, wr))
            if self.gyroscopic:
                tau = tau + cross(omega, J @ omega + np.asarray(h, dtype=float))
        return tau


@dataclass(frozen=True)
class EigenaxisSlew:
    """A rest-to-rest rotation from q0 to q1 about their fixed eigenaxis e with
    the angular rate at most rate_limit (rad/s) and the acceleration at most
    accel_limit (rad/s^2): a trapezoidal (or, when the rate limit is not reached,
    triangular) profile of the angle theta(t), starting at t0 (s).

    reference(t) -> (q_r, omega_r, omegadot_r): q_r = q0 ⊗ (cos theta/2, e sin theta/2),
    omega_r = e theta', omegadot_r = e theta'' in the reference's own axes (e is
    the same in body and reference axes: the rotation is about it)."""

    q0: np.ndarray
    q1: np.ndarray
    rate_limit: float
    accel_limit: float
    t0: float = 0.0

    def __post_init__(self):
        for name in ("rate_limit", "accel_limit"):
            if not getattr(self, name) > 0:
                raise ParameterError(name, f"{getattr(self, name)}: must be positive")
        qd = error_quaternion(self.q1, self.q0)        # q0* ⊗ q1, the rotation to do
        s = np.linalg.norm(qd[1:])
        angle = 2.0 * np.arctan2(s, qd[0])
        axis = qd[1:] / s if s > 0 else np.array([1.0, 0.0, 0.0])
        object.__setattr__(self, "q0", np.asarray(self.q0, float) / np.linalg.norm(self.q0))
        object.__setattr__(self, "angle", float(angle))
        object.__setattr__(self, "axis", axis)
        a, w = self.accel_limit, self.rate_limit
        t_acc = min(w / a, np.sqrt(angle / a))          # triangular when the rate limit is not met
        t_coast = max(0.0, angle / (a * t_acc) - t_acc) if t_acc > 0 else 0.0
        object.__setattr__(self, "t_acc", float(t_acc))
        object.__setattr__(self, "t_coast", float(t_coast))

    @property
    def duration(self) -> float:
        """Time from t0 to the end of the rotation, s."""
        return 2.0 * self.t_acc + self.t_coast

    def profile(self, t: float) -> tuple[float, float, float]:
        """(theta rad, theta' rad/s, theta'' rad/s^2) at time t."""
        return trapezoid(t - self.t0, self.accel_limit, self.t_acc, self.t_coast, self.angle)

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        th, thd, thdd = self.profile(t)
        e = self.axis
        qr = quaternion_product(self.q0, np.concatenate([[np.cos(th / 2)], np.sin(th / 2) * e]))
        return qr, thd * e, thdd * e


def trapezoid(tau: float, a: float, ta: float, tc: float, angle: float) -> tuple[float, float, float]:
    """(theta rad, theta' rad/s, theta'' rad/s^2) of EigenaxisSlew's profile tau s
    after its start: accelerate at a rad/s^2 for ta s, coast for tc s,
    decelerate for ta s, then hold ``angle`` rad. Scalars only: kernels.py
    compiles this very function (one formula for both controllers)."""
    w_peak = a * ta
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau < ta:
        return 0.5 * a * tau ** 2, a * tau, a
    th1 = 0.5 * a * ta ** 2
    if tau < ta + tc:
        return th1 + w_peak * (tau - ta), w_peak, 0.0
    if tau < 2 * ta + tc:
        d = tau - ta - tc
        return th1 + w_peak * tc + w_peak * d - 0.5 * a * d ** 2, w_peak - a * d, -a
    return angle, 0.0, 0.0
