"""The scenario's input profiles evaluated in compiled code, from their numeric
encoding (inputs.encode_inputs), with exactly the arithmetic of profiles.py."""
from __future__ import annotations

import math

from ..dynamics.fast.jit import kernel
from .profiles import CONSTANT, RAMP, SINE, STEP


@kernel(error_model="numpy")
def profile_value(t, kind, start, count, params):
    """u(t) of one profile from its code and parameters, with exactly the
    arithmetic of profiles.py (same operations in the same order)."""
    p = params[start:start + count]
    if kind == CONSTANT:
        return p[0]
    if kind == STEP:                        # time, after, before
        return p[1] if t >= p[0] else p[2]
    if kind == RAMP:                        # start, end, after, before
        if t <= p[0]:
            return p[3]
        if t >= p[1]:
            return p[2]
        return p[3] + (p[2] - p[3]) * (t - p[0]) / (p[1] - p[0])
    if kind == SINE:                        # amplitude, frequency, phase, offset
        return p[3] + p[0] * math.sin(2.0 * math.pi * p[1] * t + p[2])
    # TABLE: n times then n values; i = the last time <= t (bisect_right - 1)
    n = count // 2
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if t < p[mid]:
            hi = mid
        else:
            lo = mid + 1
    i = lo - 1
    if i < 0:
        return p[n]
    if i >= n - 1:
        return p[2 * n - 1]
    return p[n + i] + (p[n + i + 1] - p[n + i]) * (t - p[i]) / (p[i + 1] - p[i])


@kernel(error_model="numpy")
def input_vector(t, kind, start, count, params, prof, slot, weight, u):
    """Fill u (the kernel's input vector) at time t from an EncodedInputs' arrays."""
    for i in range(u.shape[0]):
        u[i] = 0.0
    for m in range(prof.shape[0]):
        p = prof[m]
        u[slot[m]] += weight[m] * profile_value(t, kind[p], start[p], count[p], params)
