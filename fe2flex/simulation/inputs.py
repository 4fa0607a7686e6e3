"""The scenario's [[input]] entries as the wheel drive and the loads the dynamics
takes (fe2flex.dynamics.inputs: WheelDrive, Loads).

A wheel axis no input drives keeps the drive its kind implies
(fe2flex.dynamics.inputs.DEFAULT_MODES, schemas/scenario.md): a VSCMG's gimbal and
spin take zero motor torque; a reaction wheel's gimbal and a CMG's spin are held at
zero acceleration.

``encode_inputs`` gives the same inputs as arrays for the compiled integrator loop
(fe2flex.simulation.compiled), which evaluates them without calling back into Python.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.inputs import DEFAULT_MODES, Loads, WheelDrive


class _WheelInputs:
    """(t, y) -> (gimbal_value (K,), spin_value (K,)) from the profiles."""

    def __init__(self, K, gimbal, spin):
        self._K, self._gimbal, self._spin = K, gimbal, spin

    def __call__(self, t, y=None):
        g = np.zeros(self._K)
        s = np.zeros(self._K)
        for j, p in self._gimbal:
            g[j] = p(t)
        for j, p in self._spin:
            s[j] = p(t)
        return g, s


class _LoadInputs:
    """(t, y) -> (f (3,) N, g (3,) N m about O, body; Q (N,)) from the profiles."""

    def __init__(self, N, force, torque, modal):
        self._N, self._f, self._g, self._q = N, force, torque, modal

    def __call__(self, t, y=None):
        f = np.zeros(3)
        g = np.zeros(3)
        Q = np.zeros(self._N)
        for d, p in self._f:
            f += d * p(t)
        for d, p in self._g:
            g += d * p(t)
        for k, p in self._q:
            Q[k] += p(t)
        return f, g, Q


def make_drive(scenario, model) -> WheelDrive | None:
    """The WheelDrive of a fitted scenario (None for a model without wheels)."""
    K = model.n_wheels
    if K == 0:
        return None
    gm = [DEFAULT_MODES[k][0] for k in model.wheels.kind]
    sm = [DEFAULT_MODES[k][1] for k in model.wheels.kind]
    gimbal, spin = [], []
    for i in scenario.inputs:
        if i.target == "wheel":
            (gm if i.axis == "gimbal" else sm)[i.wheel] = i.kind
            (gimbal if i.axis == "gimbal" else spin).append((i.wheel, i.profile))
    return WheelDrive(gm, sm, _WheelInputs(K, gimbal, spin) if (gimbal or spin) else None)


def make_loads(scenario, model) -> Loads | None:
    """The Loads of a fitted scenario (None when it has no load inputs)."""
    force, torque, modal = [], [], []
    for i in scenario.inputs:
        if i.target != "load":
            continue
        if i.load == "modal":
            modal.append((i.mode, i.profile))
        else:
            (force if i.load == "force" else torque).append((np.asarray(i.direction, float), i.profile))
    if not (force or torque or modal):
        return None
    return Loads(_LoadInputs(model.n_modes, force, torque, modal))


@dataclass(frozen=True)
class EncodedInputs:
    """A fitted scenario's inputs as numbers (compiled.input_vector evaluates them).

    Profiles p = 0..P-1: kind (P,) int64, the codes of profiles.py; start (P,)
    int64 and count (P,) int64, where its parameters() sit in ``params`` (float64).
    Terms m = 0..M-1, in scenario order: u[slot[m]] += weight[m] * profile[prof[m]](t),
    u = [gimbal values (K), spin values (K), f (3) N, g (3) N m, Q (N)] as the
    dynamics kernel takes it (fe2flex.dynamics.Dynamics.compiled_rhs), size = len(u).
    The sums run in the order of _WheelInputs and _LoadInputs, so u is bit for bit
    what make_drive and make_loads give."""

    kind: np.ndarray
    start: np.ndarray
    count: np.ndarray
    params: np.ndarray
    prof: np.ndarray
    slot: np.ndarray
    weight: np.ndarray
    size: int

    def arrays(self) -> tuple:
        """The arrays in the order compiled.input_vector takes them."""
        return self.kind, self.start, self.count, self.params, self.prof, self.slot, self.weight


def encode_inputs(scenario, model) -> EncodedInputs:
    """The EncodedInputs of a fitted scenario on ``model`` (FlexModel)."""
    K, N = model.n_wheels, model.n_modes
    kind, start, count, params = [], [], [], []
    terms = []                      # (slot, profile index, weight)
    for i in scenario.inputs:
        p = len(kind)
        values = i.profile.parameters()
        kind.append(i.profile.code)
        start.append(len(params))
        count.append(len(values))
        params.extend(values)
        if i.target == "wheel":
            terms.append((i.wheel + (K if i.axis == "spin" else 0), p, 1.0))
        elif i.load == "modal":
            terms.append((2 * K + 6 + i.mode, p, 1.0))
        else:
            base = 2 * K + (0 if i.load == "force" else 3)
            terms += [(base + a, p, float(d)) for a, d in enumerate(i.direction)]
    ints = lambda v: np.array(v, dtype=np.int64)  # noqa: E731
    slot, prof, weight = (zip(*terms) if terms else ((), (), ()))
    return EncodedInputs(kind=ints(kind), start=ints(start), count=ints(count),
                         params=np.array(params, dtype=float), prof=ints(prof), slot=ints(slot),
                         weight=np.array(weight, dtype=float), size=2 * K + 6 + N)
