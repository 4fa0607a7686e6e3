"""The operating point of a linearisation: a state of the non-linear model, how
each wheel axis is driven and the input values there.

Rest (the default), a steady spin (``omega``), stored wheel momenta
(``wheel_speed``), gimbal angles, a static deflection (``eps``): any state of
fe2flex.dynamics.StateLayout. ``trimmed`` moves such a point to the nearest
equilibrium the inputs and the elastic coordinates can reach (the centrifugal
static deflection of a spinning body and the gimbal holding torques).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..dynamics import DEFAULT_MODES, DRIVE_MODES, StateLayout
from ..errors import ParameterError

#: the hypotheses a linearisation is taken of: the full model's terms (docs/theory.md
#: §3-§4), with N = 0 (rigid) or a = v = 0 (no-translation)
LINEARIZABLE = ("full", "rigid", "no-translation")


@dataclass(frozen=True)
class OperatingPoint:
    """y: the non-linear state (StateLayout of the model's N and K: quaternion
    body to inertial, omega rad/s body, eps, eps_dot, gimbal_angle rad,
    gimbal_rate rad/s, wheel_speed rad/s); gimbal_mode, spin_mode: per wheel
    "torque" or "acceleration" (fe2flex.dynamics.WheelDrive); gimbal_value,
    spin_value (K,): the motor torque N m or prescribed acceleration rad/s^2 of
    each axis; force (3,) N and torque (3,) N m about O, body components;
    modal_force (N,); hypotheses: one of LINEARIZABLE."""

    y: np.ndarray
    gimbal_mode: tuple
    spin_mode: tuple
    gimbal_value: np.ndarray
    spin_value: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    modal_force: np.ndarray
    hypotheses: str = "full"

    def __post_init__(self):
        if self.hypotheses not in LINEARIZABLE:
            raise ParameterError("hypotheses", f"{self.hypotheses!r}: linearize takes one of "
                                 f"{', '.join(LINEARIZABLE)}")
        for name in ("gimbal_mode", "spin_mode"):
            for j, m in enumerate(getattr(self, name)):
                if m not in DRIVE_MODES:
                    raise ParameterError(name, f"wheel {j}: {m!r} is not one of {', '.join(DRIVE_MODES)}")

    @classmethod
    def at_state(cls, model, hypotheses: str = "full", **state) -> "OperatingPoint":
        """The point at the state given by StateLayout part names (omega=...,
        wheel_speed=..., gimbal_angle=..., eps=..., quaternion=...; the rest 0,
        identity attitude), wheels driven as their kind implies
        (fe2flex.dynamics.DEFAULT_MODES), all inputs zero."""
        lay = StateLayout(model.n_modes, model.n_wheels)
        try:
            y = lay.pack(**state)
        except Exception as e:  # a ScenarioError naming the part
            raise ParameterError("state", str(e).removeprefix("state")) from None
        q = y[lay.quaternion]
        y[lay.quaternion] = q / np.linalg.norm(q)
        K, N = model.n_wheels, model.n_modes
        kinds = model.wheels.kind
        return cls(y=y, gimbal_mode=tuple(DEFAULT_MODES[k][0] for k in kinds),
                   spin_mode=tuple(DEFAULT_MODES[k][1] for k in kinds), gimbal_value=np.zeros(K),
                   spin_value=np.zeros(K), force=np.zeros(3), torque=np.zeros(3), modal_force=np.zeros(N),
                   hypotheses=hypotheses)

    @classmethod
    def from_scenario(cls, model, scenario) -> "OperatingPoint":
        """The scenario's [initial] state, its drive (which axes its inputs drive
        by torque or acceleration; with a [controller] table, the axes the
        controller commands driven as it commands them: the plant it sees, its
        command zero) and its input values at t = 0."""
        from ..simulation.closed_loop import controlled_scenario
        from ..simulation.inputs import make_drive, make_loads
        from ..simulation.run import initial_state, make_dynamics
        sc = controlled_scenario(model, scenario.fitted(model))
        hyp = sc.hypotheses
        if hyp not in LINEARIZABLE:
            raise ParameterError("hypotheses", f"{sc.source}: [simulation].hypotheses = {hyp!r}: "
                                 f"linearize takes one of {', '.join(LINEARIZABLE)}")
        dyn = make_dynamics(model, sc, hypotheses=hyp)
        y = initial_state(dyn, sc)
        K, N = model.n_wheels, model.n_modes
        drive = make_drive(sc, model)
        gm = drive.gimbal_mode if drive is not None else ()
        sm = drive.spin_mode if drive is not None else ()
        gv, sv = drive(0.0, y) if drive is not None else (np.zeros(0), np.zeros(0))
        loads = make_loads(sc, model)
        f, g, Q = loads(0.0, y, N) if loads is not None else (np.zeros(3), np.zeros(3), np.zeros(N))
        return cls(y=y, gimbal_mode=tuple(gm), spin_mode=tuple(sm), gimbal_value=np.array(gv, float).reshape(K),
                   spin_value=np.array(sv, float).reshape(K), force=np.array(f, float),
                   torque=np.array(g, float), modal_force=np.array(Q, float), hypotheses=hyp)

    def layout(self, model) -> StateLayout:
        return StateLayout(model.n_modes, model.n_wheels)

    def with_inputs(self, **values) -> "OperatingPoint":
        """A copy with some of gimbal_value, spin_value, force, torque, modal_force replaced."""
        return replace(self, **{k: np.asarray(v, dtype=float) for k, v in values.items()})

    def with_state(self, y) -> "OperatingPoint":
        return replace(self, y=np.asarray(y, dtype=float))
