"""The closed loop of a built-in controller in one compiled loop: the
controller (fe2flex.control.kernels) and the DOP853 segments (step_loop.advance)
alternate in numba, and Python gets control back only between slices of about
compiled.SLICE_SECONDS of wall time (progress, Ctrl-C), as an open-loop run.

The semantics are closed_loop.py's Python driver's, step for step: at each
sample t_k the controller reads the state with the sample's row of the
pre-drawn noise, its command is held over [t_k, t_k+1) and the method restarts
at t_k and at every input breakpoint inside the period (the same edges, the
same output rows, the same step-size carry, the same bounds); a slice may end
inside a period or between two, which changes nothing in the result.

    loop = CompiledClosedLoop(dyn, enc, y0, scenario, options, cm, cs)
    loop.run(ts, edges, offsets, noise, times, Y, rec, command, progress)
"""
from __future__ import annotations

import time as _time

import numpy as np
from numba import njit

from ..control import kernels
from ..errors import SimulationError
from . import compiled, dop853, step_loop
from .closed_loop import control_failure

#: cl array fields: the sample being integrated; whether its command is set
CL_SAMPLE, CL_COMMANDED = 0, 1


@njit(cache=True, error_model="numpy")
def run_samples(coupled, m, w, enc, hold, b, st, ctl, lim, budget, cm, cs, ts, edges, offsets, noise, times, Y,
                rec, command, cl):
    """From sample cl[CL_SAMPLE] on: the controller's command (into hold, rec[k]
    and command[k]), then the period's segments edges[offsets[k]:offsets[k+1]+1]
    (step_loop.advance), for at most about ``budget`` evaluations. Returns
    dop853's DONE, SLICE (call again) or failure code, or CONTROL_FAILED +
    kernels' status when the controller fails."""
    nfev_stop = st[dop853.ST_NFEV] + budget
    nc = ts.shape[0] - 1
    while cl[CL_SAMPLE] < nc:
        k = cl[CL_SAMPLE]
        if cl[CL_COMMANDED] == 0:
            status = kernels.control_sample(ts[k], b.y, noise[k], cm, cs, command[k], rec[k])
            if status != kernels.OK:
                return CONTROL_FAILED + status
            for i in range(hold.shape[0]):
                hold[i] = command[k, i]
            # as CompiledRun.advance starts a call: segment 0, not started, the
            # next output row the first after the current time
            st[dop853.ST_SEG] = 0.0
            st[dop853.ST_STARTED] = 0.0
            st[dop853.ST_KOUT] = np.searchsorted(times, st[dop853.ST_T], side="right")
            cl[CL_COMMANDED] = 1
        e = edges[offsets[k]:offsets[k + 1] + 1]
        status = step_loop.advance(step_loop.DOP853, coupled, m, w, enc, hold, b, st, e, times, Y, ctl, lim,
                                   nfev_stop - st[dop853.ST_NFEV])
        if status != dop853.DONE:
            return status
        cl[CL_SAMPLE] = k + 1
        cl[CL_COMMANDED] = 0
        if st[dop853.ST_NFEV] >= nfev_stop and k + 1 < nc:
            return dop853.SLICE
    return dop853.DONE


#: run_samples' codes for a failing controller: CONTROL_FAILED + kernels.SINGULAR / NOT_FINITE
CONTROL_FAILED = 100


class CompiledClosedLoop:
    """A closed loop of the built-in controller on the compiled DOP853 (module
    docstring): dyn, enc, y0 as compiled.CompiledRun's; sc the fitted scenario
    (tolerances, max_steps, duration); options its step_control; cm, cs the
    controller (kernels.pack_controller, kernels.controller_state)."""

    def __init__(self, dyn, enc, y0, sc, options, cm, cs):
        rtol = max(float(sc.rtol), compiled.RTOL_FLOOR)
        self.messages = [] if rtol == sc.rtol else [f"rtol {sc.rtol:g} is too small, raised to {rtol:g}"]
        self.dyn, self.enc, self.y0 = dyn, enc, np.ascontiguousarray(y0, dtype=float)
        self.run = compiled.CompiledRun(dyn, enc, y0, 0.0, rtol=rtol, atol=float(sc.atol),
                                        control=options.get("step_control", compiled.DEFAULT_CONTROL),
                                        limits=compiled.Limits.of(dyn.model, "energy" in dyn.conserves),
                                        max_steps=int(sc.max_steps), t_final=float(sc.duration))
        self.cm, self.cs = cm, cs

    @property
    def evaluations(self) -> int:
        return self.run.evaluations

    @property
    def accepted(self) -> int:
        return self.run.accepted

    @property
    def rejected(self) -> int:
        return self.run.rejected

    def _call(self, budget, ts, edges, offsets, noise, times, Y, rec, command, cl):
        r = self.run
        return run_samples(r.coupled, r.model, r.work, r.enc, r.u_hold, r.buf, r.st, r.ctl, r.lim, float(budget),
                           self.cm, self.cs, ts, edges, offsets, noise, times, Y, rec, command, cl)

    def warm_up(self) -> tuple[float, bool]:
        """Load (or compile, the first time) the loop's kernels (compiled.warm_up)
        and run_samples for these argument types, with a run of no sample;
        (seconds, whether numba compiled anything)."""
        t0 = _time.perf_counter()
        before = sum(run_samples.stats.cache_misses.values())
        _, fresh = compiled.warm_up(self.dyn, self.enc, self.y0)
        n = self.y0.shape[0]
        cs = self.cs.copy()
        ts = np.zeros(1)
        r = self.run
        run_samples(r.coupled, r.model, r.work, r.enc, r.u_hold.copy(), r.buf, r.st.copy(), r.ctl, r.lim, 0.0,
                    self.cm, cs, ts, ts, np.zeros(1, dtype=np.int64), np.zeros((0, 6 + 3 * r.K)), ts,
                    np.empty((1, n)), np.empty((0, kernels.REC_SIZE)), np.empty((0, r.nu)),
                    np.zeros(2, dtype=np.int64))
        return _time.perf_counter() - t0, fresh or sum(run_samples.stats.cache_misses.values()) > before

    def run_all(self, ts, edges, offsets, noise, times, Y, rec, command, on_slice=None) -> None:
        """Integrate every sample period of ts, filling Y (the rows of times
        after 0), rec (nc, kernels.REC_SIZE) and command (nc, nu); on_slice(run)
        after each slice. Raises SimulationError when the run or the controller
        fails."""
        r = self.run
        cl = np.zeros(2, dtype=np.int64)
        ts, edges, times = (np.ascontiguousarray(a, dtype=float) for a in (ts, edges, times))
        while True:
            n0, t0 = r.evaluations, _time.perf_counter()
            status = self._call(r.budget, ts, edges, offsets, noise, times, Y, rec, command, cl)
            dt = _time.perf_counter() - t0
            done = r.evaluations - n0
            if dt > 0 and done > 0:
                r.budget = int(min(max(done / dt * compiled.SLICE_SECONDS, 50), 1e8))
            if on_slice is not None:
                on_slice(r)
            if status == dop853.DONE:
                return
            if status >= CONTROL_FAILED:
                raise SimulationError(control_failure(status - CONTROL_FAILED == kernels.SINGULAR,
                                                      float(ts[cl[CL_SAMPLE]])))
            if status != dop853.SLICE:
                raise SimulationError(r.failure(status))
