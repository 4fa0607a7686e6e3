"""Tiny runs built in code for the output-file tests (states file, rerun recording).

The trajectory is a closed form, not a solver's output: a rigid spin at rate w
about body z (q = [cos(w t / 2), 0, 0, sin(w t / 2)], omega = [0, 0, w]), modes
ringing as eps_i = a_i sin(2 pi f_i t), gimbals turning at constant rates, and the
diagnostics of a conservative run (E and T constant, W = 0, H and P constant).
"""
from __future__ import annotations

import numpy as np

from fe2flex.model import FlexModel, SurfaceMesh, WheelCluster
from fe2flex.simulation.trajectory import Trajectory

SPIN_RATE = 0.3  # rad/s


def make_trajectory(nt: int = 21, n_modes: int = 2, n_wheels: int = 4, duration: float = 10.0,
                    seed: int = 0) -> Trajectory:
    """A Trajectory with nt samples over ``duration`` s, N modes and K wheels."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, duration, nt)
    half = 0.5 * SPIN_RATE * t
    q = np.stack([np.cos(half), 0 * t, 0 * t, np.sin(half)], axis=1)
    omega = np.tile([0.0, 0.0, SPIN_RATE], (nt, 1))
    a = 1e-3 * (1 + np.arange(n_modes))
    f = 0.5 * (1 + np.arange(n_modes))
    arg = 2 * np.pi * np.outer(t, f)
    eps = a * np.sin(arg)
    eps_dot = a * 2 * np.pi * f * np.cos(arg)
    rate = 0.01 * (1 + np.arange(n_wheels))
    speed = 100.0 + 10 * np.arange(n_wheels)
    v = np.array([0.1, 0.0, 0.0])
    return Trajectory(
        time=t, position=np.outer(t, v), velocity=np.tile(v, (nt, 1)), quaternion=q, omega=omega,
        eps=eps, eps_dot=eps_dot, gimbal_angle=np.outer(t, rate), gimbal_rate=np.tile(rate, (nt, 1)),
        wheel_speed=np.tile(speed, (nt, 1)), gimbal_torque=rng.normal(size=(nt, n_wheels)),
        spin_torque=rng.normal(size=(nt, n_wheels)), energy=np.full(nt, 12.5), work=np.zeros(nt),
        kinetic_energy=np.full(nt, 12.0),
        angular_momentum=np.tile([0.0, 0.0, 30.0], (nt, 1)),
        linear_momentum=np.tile(100.0 * v, (nt, 1)),
        hypotheses="full", formulation="explicit", n_rhs=1234, wall_time=0.5,
        info={"integrator": "DOP853", "message": "ok"})


def pyramid_wheels(n_wheels: int = 4, arm: float = 0.3) -> WheelCluster:
    """K wheels on a circle of radius ``arm`` in the x-y plane, gimbals along
    radial-ish tilted axes, spin axes along z at gimbal angle 0."""
    ang = 2 * np.pi * np.arange(n_wheels) / max(n_wheels, 1)
    pos = arm * np.stack([np.cos(ang), np.sin(ang), 0 * ang], axis=1)
    g = np.stack([np.cos(ang), np.sin(ang), 0 * ang], axis=1)
    s = np.tile([0.0, 0.0, 1.0], (n_wheels, 1))
    ones = np.ones(n_wheels)
    return WheelCluster(pos, g, s, 5 * ones, 0.02 * ones, 0.03 * ones, 0.02 * ones, 0.025 * ones,
                        kind=("vscmg",) * n_wheels)


def plate_surface(n_modes: int = 2, side: float = 2.0, n: int = 3) -> SurfaceMesh:
    """An n x n grid of points on a square plate of ``side`` m in the z = 0 plane,
    two triangles per cell; mode i bends it as z = (x / side)^(i + 1) (tip displacement 1)."""
    x, y = np.meshgrid(np.linspace(0, side, n), np.linspace(-side / 2, side / 2, n), indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), np.zeros(n * n)], axis=1)
    tri = []
    for i in range(n - 1):
        for j in range(n - 1):
            a, b, c, d = i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1
            tri += [(a, b, c), (a, c, d)]
    shapes = np.zeros((n_modes, n * n, 3))
    for i in range(n_modes):
        shapes[i, :, 2] = (pts[:, 0] / side) ** (i + 1)
    return SurfaceMesh(pts, np.array(tri), shapes)


def make_model(n_modes: int = 2, n_wheels: int = 4, surface: bool = True) -> FlexModel:
    """A rigid-inertia model with N placeholder modes (invariants zero except the
    modal matrices), K wheels and, optionally, the plate surface."""
    z = np.zeros
    return FlexModel(
        mass=100.0, first_moment=z(3), inertia=np.diag([10.0, 12.0, 15.0]),
        frequency=0.5 * (1 + np.arange(n_modes)), modal_mass=np.eye(n_modes),
        modal_stiffness=np.diag((np.pi * (1 + np.arange(n_modes))) ** 2), modal_damping=z((n_modes, n_modes)),
        L=z((n_modes, 3)), S=z((n_modes, 3)), G=z((n_modes, 3, 3)), P=z((n_modes, n_modes, 3)),
        H=z((n_modes, n_modes, 3, 3)), wheels=pyramid_wheels(n_wheels),
        surface=plate_surface(n_modes) if surface else None, source="synthetic")
