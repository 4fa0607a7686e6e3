"""The stiff-mode integrator ("stiff"): DOP853 on the dynamics with their linear
modal part advanced exactly (Lawson's integrating factor; docs/theory.md §9).

A model with a few high modes (the plate of sample_meshes/calculix/make_plate.py:
8 modes to 781 Hz) holds DOP853 to steps under STABILITY_LIMIT / omega_max
whatever the tolerance asks; here the modal oscillators (with their damping, and
the platform's and wheels' linear response to them) are turned exactly over each
step (stiff_flow.py) and DOP853 integrates only what is left (lawson.py), so
its step follows its error estimate. Everything else is the compiled DOP853
run's (compiled.CompiledRun, the one loop of step_loop.py with the scheme
lawson.Lawson): slices, Ctrl-C, limits, max_steps, held inputs
for a closed loop, progress, and the diagnostics of the states it returns, so
E − E0 − W, P and H are measured on this integrator's own solution, as for any
other (the work W is a state it integrates along, §3.6).

    run = StiffRun(dyn, enc, y0, 0.0, rtol=1e-10, atol=1e-12)
    run.advance(edges, times, Y)            # as CompiledRun.advance

The linear part is taken at the state where each segment between input
breakpoints (each control sample in a closed loop) starts: at the current
gimbal angles, wheel modes and deformation (stiff_flow.linear_part).
"""
from __future__ import annotations

import time as _time

import numpy as np

from . import lawson, step_loop
from .compiled import CompiledRun, warm_up as _warm_up_dop853
from .stiff_flow import linear_part, top_frequency


class StiffRun(CompiledRun):
    """compiled.CompiledRun with the linear modal part integrated exactly (module
    docstring); the same arguments. ``notes``: what the run's messages say about
    the linear part (its size and top frequency, or why there is none)."""

    def __init__(self, dyn, enc, y0, t0: float = 0.0, **kwargs):
        super().__init__(dyn, enc, y0, t0, **kwargs)
        self.fw, self.x = lawson.scratch(self.buf.y.shape[0], self.model.N)
        self._take_linear_part()
        self.notes = [self.note] if self.note else []
        if self.lin.n:
            f = top_frequency(self.lin) / (2 * np.pi)
            self.notes.append(f"stiff: {self.lin.n} modal oscillators up to {f:.4g} Hz advanced exactly "
                              f"(Lawson DOP853, docs/theory.md §9)")

    def _take_linear_part(self) -> None:
        self.lin, self.note = linear_part(self, self.buf.y, self.t)
        self.scheme = lawson.Lawson(self.lin, self.fw, self.x, lawson.step_limit(self.lin))

    def advance(self, edges, times, Y, progress=None, duration: float | None = None) -> None:
        """CompiledRun.advance, the linear part retaken where each segment starts."""
        edges = np.ascontiguousarray(edges, dtype=float)
        total = float(edges[-1]) if duration is None else duration
        for i in range(max(edges.shape[0] - 1, 1)):
            if i > 0:
                self._take_linear_part()
            super().advance(edges[i:i + 2], times, Y, progress, total)


def warm_up(dyn, enc, y0) -> tuple[float, bool]:
    """compiled.warm_up for this integrator: (seconds, whether numba compiled)."""
    t0 = _time.perf_counter()
    spent, fresh = _warm_up_dop853(dyn, enc, y0)
    before = sum(step_loop.advance.stats.cache_misses.values())
    run = StiffRun(dyn, enc, y0, 0.0, rtol=1e-6, atol=1e-9)
    run.advance(np.zeros(1), np.zeros(1), np.empty((1, len(y0))))
    fresh = fresh or sum(step_loop.advance.stats.cache_misses.values()) > before
    return _time.perf_counter() - t0, fresh

