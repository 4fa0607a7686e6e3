"""The compiled integrator loop (step_loop.py) seen from Python: a run in slices,
stopped by Ctrl-C within a slice, bounded by physical limits, with progress.

scipy's solve_ivp costs about 20 us of Python per right-hand-side evaluation,
more than the kernel itself (fe2flex.dynamics.fast) at small N; here the whole
integration runs in compiled code and comes back to Python only between slices
(about SLICE_SECONDS of wall time each): to report progress and to let a pending
KeyboardInterrupt surface, which simulate() turns into errors.Interrupted.

    run = CompiledRun(dyn, enc, y0, t0, rtol=1e-10, atol=1e-12)
    run.advance(edges, times, Y, progress=None)   # through the segments of edges
    run.t, run.y, run.evaluations, run.accepted, run.rejected

A segment with constant inputs from Python (a controller's command held over one
sample period, the integrator restarting at each sample):

    run = CompiledRun(dyn, encode_inputs(scenario, model), y0, 0.0, rtol=..., atol=...)
    for k in range(n):
        run.hold(u_k)                         # (nu,) added to the scenario's profiles
        run.advance(np.array([t[k], t[k + 1]]), times_k, Y_k)

Each advance call restarts the method at edges[0] (= run.t: the inputs may jump
there; the step size is carried over) and costs 30-110 us of Python and dispatch
(benchmarks/bench_simulate.py measures it; the range is the machine's load)
against 1-4 ms to integrate 0.1 s of the demo spacecraft: a few per cent of a
0.1 s control period. u = [gimbal values (K), spin values (K), f (3) N,
g (3) N m, Q (N)] (fe2flex.dynamics.inputs.input_starts); times_k / Y_k: output
times in (t_k, t_k+1] and the array their states go to (rows at or before run.t
are left alone).

Physical limits (Limits.of): a run is stopped with a SimulationError naming the
quantity when |omega| or a wheel rate exceeds what makes a point at the body's
(or wheel's) radius of gyration move at TIP_SPEED_LIMIT, when the mass-weighted
RMS modal displacement sqrt(eps^T m eps / M) exceeds the radius of gyration of
the structure (the body deformed by more than its own size, far past the linear
range of docs/theory.md §1.2), or, for hypotheses that conserve energy, when
|E - E0 - W| exceeds ENERGY_LIMIT of the energy scale (checked at slice ends);
and after max_steps attempted steps.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import numpy as np

from ..dynamics.fast import diagnostics_size, sample_diagnostics, workspace
from ..dynamics.fast.jit import kernel
from ..errors import SimulationError
from . import dop853, step_loop
from .compiled_inputs import input_vector, profile_value  # noqa: F401  (re-exported: the tests use them here)
from .dop853 import RTOL_FLOOR  # noqa: F401

#: wall time a slice of the compiled loop aims at, s (Ctrl-C acts within one)
SLICE_SECONDS = 0.05
#: m/s: the speed at which rotation would move a point at the radius of gyration;
#: the centripetal stress rho v^2 there (1e10 Pa at 2700 kg/m^3) is several times
#: the strength of any structural material, so no real spacecraft or wheel gets near
TIP_SPEED_LIMIT = 2000.0
#: |E - E0 - W| over the energy scale beyond which a run is not integrating its model
ENERGY_LIMIT = 0.1
#: attempted steps after which a run stops, unless [simulation].max_steps says otherwise
DEFAULT_MAX_STEPS = 10_000_000
SUCCESS_MESSAGE = "The solver successfully reached the end of the integration interval."
STEP_MESSAGE = "Required step size is less than spacing between numbers."


@dataclass(frozen=True)
class StepControl:
    """beta: Hairer's stabilised step control (0: off, scipy's controller); carry:
    keep the step size across input breakpoints (dop853.py's docstring)."""

    beta: float = 0.0
    carry: bool = False


#: solve_ivp's step control exactly (the tests compare the two step for step)
SCIPY_CONTROL = StepControl(0.0, False)
#: the default: see README, "Step control" (rejected steps on the demo slew)
DEFAULT_CONTROL = StepControl(0.04, True)


@dataclass(frozen=True)
class Limits:
    """Physical bounds of a run (module docstring): omega rad/s, modal (eps^T m
    eps, kg m^2), energy (fraction, 0 = off), gimbal_rate and spin (K,) rad/s,
    and the radii they come from (for the messages)."""

    omega: float
    modal: float
    energy: float
    gimbal_rate: np.ndarray
    spin: np.ndarray
    radius: float

    @classmethod
    def of(cls, model, conserves_energy: bool = True) -> "Limits":
        """The limits derived from a FlexModel (module docstring)."""
        J = model.inertia_about_com
        r = math.sqrt(max(np.trace(J), 0.0) / (2.0 * model.mass)) if model.mass > 0 else 0.0
        w = model.wheels
        with np.errstate(divide="ignore", invalid="ignore"):
            rg = np.where(w.mass > 0, np.sqrt(w.Yg / np.where(w.mass > 0, w.mass, 1.0)), 0.0)
            rs = np.where(w.mass > 0, np.sqrt(w.Iws / np.where(w.mass > 0, w.mass, 1.0)), 0.0)
        rate = lambda radius: np.where(radius > 0, TIP_SPEED_LIMIT / np.where(radius > 0, radius, 1.0),  # noqa: E731
                                       np.inf)
        return cls(omega=float(rate(np.array(r))), modal=model.mass * r * r if r > 0 else np.inf,
                   energy=ENERGY_LIMIT if conserves_energy else 0.0, gimbal_rate=rate(rg), spin=rate(rs),
                   radius=r)

    def array(self) -> np.ndarray:
        return np.concatenate(([self.omega, self.modal, self.energy], self.gimbal_rate, self.spin)).astype(float)

    def message(self, which: int, value: float, K: int) -> str:
        v = TIP_SPEED_LIMIT
        if which == dop853.LIM_OMEGA:
            return (f"|omega| = {value:.4g} rad/s exceeds {self.omega:.4g} rad/s, the rate at which a point at the "
                    f"radius of gyration {self.radius:.3g} m would move at {v:g} m/s")
        if which == dop853.LIM_MODAL:
            return (f"modal amplitude: the RMS displacement sqrt(eps^T m eps / M) = "
                    f"{value / math.sqrt(self.modal / self.radius ** 2):.4g} m exceeds the radius of gyration "
                    f"{self.radius:.3g} m")
        if which == dop853.LIM_ENERGY:
            return (f"energy: E - E0 - W = {value:.3g} of the energy scale (limit {self.energy:g}): the energy grew "
                    f"far beyond the work done")
        j = which - dop853.LIM_WHEELS
        axis, lim = ("gimbal rate", self.gimbal_rate) if j < K else ("wheel speed", self.spin)
        j = j % K
        return (f"wheel {j} {axis} = {value:.4g} rad/s exceeds {lim[j]:.4g} rad/s, the rate at which a point at "
                f"its radius of gyration would move at {v:g} m/s")


@dataclass(frozen=True)
class Progress:
    """What a progress callback receives: phase "compile" (the kernels are being
    loaded or compiled; wall = seconds so far, 0 at the start), "integrate" (after
    each slice), "done", or "stopped" (the run raised: interrupted, diverging or
    failed; time is where it stopped); time and duration s (simulated); steps, rejected,
    evaluations; wall s since the phase began."""

    phase: str
    time: float
    duration: float
    steps: int
    rejected: int
    evaluations: int
    wall: float
    #: phase "compile", when it ends: "compiled" (numba compiled kernels, the first
    #: time after install or a change) or "loaded" (from numba's cache)
    note: str = ""


class CompiledRun:
    """One integration by the compiled DOP853 (module docstring). dyn: a
    Dynamics on the numba backend; enc: its scenario's EncodedInputs; y0 (n,) at
    t0 s; rtol, atol as solve_ivp's; control: StepControl; limits: Limits (None:
    none); max_steps: attempted steps; t_final: the scenario's end (its inputs
    are not clamped there, as solve_ivp's are not)."""

    def __init__(self, dyn, enc, y0, t0: float = 0.0, *, rtol: float, atol: float,
                 control: StepControl = DEFAULT_CONTROL, limits: Limits | None = None,
                 max_steps: int = DEFAULT_MAX_STEPS, t_final: float = np.inf):
        kern = dyn.kernel
        if kern is None:
            raise SimulationError("the compiled loop needs the numba backend")
        self.model = kern.model
        self.K = kern.K
        self.coupled = dop853.formulation_flag(dyn.formulation)
        self.enc = enc.arrays()
        self.nu = enc.size
        self.work = workspace(self.model)
        y0 = np.ascontiguousarray(y0, dtype=float)
        self.buf = dop853.buffers(y0, self.nu, kern.nacc)
        self.u_hold = np.zeros(self.nu)
        self.limits = limits
        inf = np.full(2 * self.K, np.inf)
        self.lim = limits.array() if limits is not None else np.concatenate(([np.inf, np.inf, 0.0], inf))
        self.ctl = np.array([rtol, atol, control.beta, float(control.carry), float(max_steps), t_final])
        self.st = np.zeros(dop853.ST_SIZE)
        self.st[dop853.ST_T] = t0
        E0 = dop853.energy_at(self.buf.y, self.model, self.work, self.buf.diag)
        self.st[dop853.ST_E0] = E0
        self.st[dop853.ST_ESCALE] = abs(E0)
        self.budget = 2000             # evaluations in the first slice; then sized to SLICE_SECONDS
        self.scheme = step_loop.DOP853

    # -- state -------------------------------------------------------------------
    @property
    def t(self) -> float:
        return float(self.st[dop853.ST_T])

    @property
    def y(self) -> np.ndarray:
        return self.buf.y.copy()

    @property
    def evaluations(self) -> int:
        return int(self.st[dop853.ST_NFEV])

    @property
    def accepted(self) -> int:
        return int(self.st[dop853.ST_NACC])

    @property
    def rejected(self) -> int:
        return int(self.st[dop853.ST_NREJ])

    def hold(self, u) -> None:
        """Constant inputs (nu,) added to the profiles from now on."""
        u = np.asarray(u, dtype=float)
        if u.shape != (self.nu,):
            raise SimulationError(f"hold: {u.shape[0] if u.ndim == 1 else u.shape} inputs, expected {self.nu}")
        self.u_hold[:] = u

    # -- integration -------------------------------------------------------------
    def advance(self, edges, times, Y, progress=None, duration: float | None = None) -> None:
        """Integrate from run.t = edges[0] through every segment of ``edges`` (s,
        increasing), filling Y[k] (k with times[k] > run.t) with the state at
        times[k]; progress(Progress) after each slice. Raises SimulationError
        when the run fails or crosses a limit."""
        st = self.st
        # a state already beyond a limit (e.g. [initial] omega = 1e300: its square
        # overflows, every step is rejected and, at t = 0, no step is ever too small
        # against the spacing of t) is refused before the loop, not after hours of it
        if dop853.bound_crossed(self.buf.y, self.model, self.lim, st):
            which, value = int(st[dop853.ST_WHICH]), float(st[dop853.ST_VALUE])
            what = self.limits.message(which, value, self.K) if self.limits is not None else "a limit"
            raise SimulationError(f"the state at t = {self.t:.6g} s is already beyond a limit: {what}")
        edges = np.ascontiguousarray(edges, dtype=float)
        times = np.ascontiguousarray(times, dtype=float)
        st[dop853.ST_SEG] = 0.0
        st[dop853.ST_STARTED] = 0.0
        st[dop853.ST_KOUT] = float(np.searchsorted(times, self.t, side="right"))
        total = float(edges[-1]) if duration is None else duration
        start = _time.perf_counter()
        while True:
            n0, t0 = self.evaluations, _time.perf_counter()
            status = self._loop(edges, times, Y)
            dt = _time.perf_counter() - t0
            done = self.evaluations - n0
            if dt > 0 and done > 0:
                self.budget = int(min(max(done / dt * SLICE_SECONDS, 50), 1e8))
            if progress is not None:
                progress(Progress("integrate", self.t, total, self.accepted, self.rejected, self.evaluations,
                                  _time.perf_counter() - start))
            if status == dop853.DONE:
                return
            if status != dop853.SLICE:
                raise SimulationError(self.failure(status))

    def _loop(self, edges, times, Y) -> int:
        """One slice of the compiled loop, with the run's scheme (step_loop.DOP853 here;
        stiff.StiffRun sets a lawson.Lawson)."""
        return step_loop.advance(self.scheme, self.coupled, self.model, self.work, self.enc, self.u_hold, self.buf,
                                 self.st, edges, times, Y, self.ctl, self.lim, float(self.budget))

    def failure(self, status: int) -> str:
        """The SimulationError message of a failing advance status."""
        t = self.t
        if status == dop853.STEP_TOO_SMALL:
            return f"integration failed at t = {t:.6g} s: {STEP_MESSAGE}"
        if status == dop853.NOT_FINITE:
            cause = int(self.st[dop853.ST_WHICH])
            if cause == step_loop.NF_SLOPE:
                return (f"non-finite state derivative at t = {t:.6g} s: the right-hand side overflows at a finite "
                        f"state (the run is diverging)")
            if cause == step_loop.NF_TRIALS:
                return (f"non-finite trial steps at t = {t:.6g} s: every step tried from there overflowed, down to "
                        f"{self.st[dop853.ST_VALUE]:.3g} s (the run is diverging)")
            return f"non-finite state at t = {t:.6g} s"
        if status == dop853.MAX_STEPS:
            return (f"stopped at t = {t:.6g} s after {int(self.ctl[dop853.CT_MAX_STEPS])} steps "
                    f"([simulation].max_steps; {self.rejected} of them rejected)")
        which, value = int(self.st[dop853.ST_WHICH]), float(self.st[dop853.ST_VALUE])
        what = self.limits.message(which, value, self.K) if self.limits is not None else "a limit"
        return f"diverging at t = {t:.6g} s: {what}"


def _misses() -> int:
    return sum(sum(f.stats.cache_misses.values()) for f in (step_loop.advance, _diagnose))


#: the formulations (dop853.EXPLICIT, COUPLED) whose loop this process has loaded
_WARM: set = set()


def warm_up(dyn, enc, y0) -> tuple[float, bool]:
    """Load (or compile, the first time after install) the compiled loop and the
    diagnostics for these argument types with a run of no segment, so that a timed
    run measures integration only; once per formulation and process (a second
    run in the same process would spend ~20 ms on a throwaway run). Returns
    (seconds it took, whether numba compiled anything rather than loading it
    from its cache)."""
    flag = dop853.formulation_flag(dyn.formulation)
    if flag in _WARM:
        return 0.0, False
    t0 = _time.perf_counter()
    before = _misses()
    run = CompiledRun(dyn, enc, y0, 0.0, rtol=1e-6, atol=1e-9)
    run.advance(np.zeros(1), np.zeros(1), np.empty((1, len(y0))))
    Y = np.ascontiguousarray(np.asarray(y0, dtype=float)[None, :])
    trajectory_diagnostics(dyn, enc, np.zeros(1), Y)
    _WARM.add(flag)
    return _time.perf_counter() - t0, _misses() > before


def cache_location() -> str:
    """Where numba keeps the compiled loop (README, "Set-up"): a directory of
    fe2flex.dynamics.fast.cache's, one per state of the compiled sources."""
    cache = getattr(step_loop.advance, "_cache", None)
    return str(getattr(cache, "_cache_path", "") or "")


# -- the diagnostics pass ----------------------------------------------------------
def trajectory_diagnostics(dyn, enc, times, Y, hold=None) -> np.ndarray:
    """(nt, 8 + 2K): T, V, P (3), H (3), gimbal and spin motor torques (K each) at
    each sample (fe2flex.dynamics.fast.diagnostics), the inputs at times[k] from
    the profiles plus hold[k] (nt, nu) when given."""
    kern = dyn.kernel
    out = np.empty((len(times), diagnostics_size(kern.K)))
    hold = np.zeros((len(times), enc.size)) if hold is None else np.ascontiguousarray(hold, dtype=float)
    _diagnose(kern.model, workspace(kern.model), enc.arrays(), np.ascontiguousarray(times, dtype=float),
              np.ascontiguousarray(Y, dtype=float), hold, np.empty(enc.size), np.empty(kern.nacc), out)
    return out


@kernel(error_model="numpy")
def _diagnose(m, w, enc, times, Y, hold, u, acc, out):
    """out[k] = sample_diagnostics at (times[k], Y[k]); u (nu,), acc (nacc,): scratch."""
    kind, start, count, params, prof, slot, weight = enc
    for k in range(times.shape[0]):
        input_vector(times[k], kind, start, count, params, prof, slot, weight, u)
        for i in range(u.shape[0]):
            u[i] += hold[k, i]
        sample_diagnostics(Y[k], u, m, w, acc, out[k])


def evaluate(coupled, model, nacc, enc, nu, t, y):
    """(dy/dt, acc) at (t, y) as the loop evaluates them (inputs at t, no clamp):
    for tests and benchmarks; the leading arguments are loop_arguments'."""
    out = np.empty(y.shape[0])
    acc = np.empty(nacc)
    dop853.rhs(t, y, np.inf, coupled, model, workspace(model), enc, np.zeros(nu), np.empty(nu), acc, out)
    return out, acc


def loop_arguments(dyn, enc) -> tuple:
    """(coupled, model, nacc, enc arrays, nu): the leading arguments of evaluate
    (coupled: dop853.EXPLICIT or COUPLED)."""
    kernel, model, nacc = dyn.compiled_rhs()
    return dop853.formulation_flag(dyn.formulation), model, nacc, enc.arrays(), enc.size
