"""The run loop: a scenario on a model, integrated into a Trajectory with the
motor torques, energy, work and momenta at every output sample (docs/theory.md §6).

Integrators, by the scenario's ``integrator`` name (schemas/scenario.md):
"DOP853" is the compiled DOP853 loop (compiled.py, dop853.py) when the dynamics
run on the numba backend (numba importable), else scipy's DOP853; "stiff" the
same loop with the linear modal part advanced exactly (stiff.py, docs/theory.md
§9); "auto" (the scenario's default) one of the two by stiff_choice.choose
(§9.5), its reason the run's first message; "scipy-DOP853"
is always scipy's (the reference the compiled loop is tested against); "RK45",
"RK23", "Radau", "BDF", "LSODA" are solve_ivp's methods. INTEGRATORS maps each
name to the integrators that can serve it, in order of preference: another
integrator (an implicit or splitting scheme for stiff models, say) plugs in as
one more object with ``available(dyn)`` and ``integrate(...)`` (see Integrator)
and a name in INTEGRATORS and in the schema's enum.

The integration restarts at every time an input profile jumps or kinks (step
times, ramp ends, table breakpoints): an embedded Runge-Kutta step control meets
a discontinuity with a cascade of rejected steps and an error it cannot see.

The per-sample figures come from the compiled diagnostics
(fe2flex.dynamics.fast.diagnostics, one assembly of the inertia terms per sample)
on the numba backend, else from the numpy reference (Dynamics.energy, .momentum:
the full mass matrix per sample); tests pin the two equal to 1e-12.
"""
from __future__ import annotations

import copy
import time as _time
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np

from ..errors import Interrupted, ScenarioError, SimulationError
from .inputs import encode_inputs, make_drive, make_loads
from .trajectory import Trajectory


def make_dynamics(model, scenario, hypotheses=None, formulation=None):
    """The fe2flex.dynamics.Dynamics for a fitted scenario on ``model``."""
    from ..dynamics import Dynamics
    return Dynamics(model, drive=make_drive(scenario, model), loads=make_loads(scenario, model),
                    hypotheses=hypotheses or scenario.hypotheses,
                    formulation=formulation or scenario.formulation)


def initial_state(dyn, scenario) -> np.ndarray:
    """The flat state y0 of the layout ``dyn.layout`` from the fitted scenario."""
    ini = scenario.initial
    parts = {k: np.asarray(ini[k], float) for k in ("position", "velocity", "quaternion", "omega",
                                                     "gimbal_angle", "gimbal_rate", "wheel_speed", "eps",
                                                     "eps_dot")}
    parts["work"] = np.zeros(1)
    return dyn.layout.pack(**parts)


# -- integrators -------------------------------------------------------------------
@dataclass
class Integration:
    """What an integrator returns: Y (nt, n) the states at the output times; nfev
    right-hand-side evaluations; messages; accepted and rejected steps (None when
    the integrator does not count them); loop "compiled" or "scipy"; wall s (the
    integration alone); hold (nt, nu) inputs held over the run besides the
    profiles (None: none), for the diagnostics."""

    Y: np.ndarray
    nfev: int
    messages: list
    loop: str
    wall: float
    accepted: int | None = None
    rejected: int | None = None
    hold: np.ndarray | None = None


@dataclass
class RunContext:
    """What an integrator is given besides the dynamics: the fitted scenario; y0;
    the output times; edges (0, the breakpoints, duration); enc, the
    EncodedInputs; progress, a callable taking compiled.Progress (or None);
    options, keyword overrides (e.g. compiled's ``step_control``); clock, the
    latest simulated time reached (s), kept for an interrupt's message."""

    scenario: object
    y0: np.ndarray
    times: np.ndarray
    edges: np.ndarray
    enc: object
    progress: Callable | None = None
    options: dict = field(default_factory=dict)
    clock: float = 0.0


class Integrator(Protocol):
    """One way to integrate a run: ``loop`` (its name in the report),
    ``available(dyn)`` (whether it serves these dynamics) and ``integrate(dyn,
    ctx) -> Integration``, raising SimulationError on failure."""

    loop: str

    def available(self, dyn) -> bool: ...

    def integrate(self, dyn, ctx: RunContext) -> Integration: ...


class CompiledDOP853:
    """compiled.CompiledRun over the whole scenario, in slices; scheme "stiff":
    stiff.StiffRun, the same loop with the linear modal part advanced exactly."""

    loop = "compiled"

    def __init__(self, scheme: str = "DOP853"):
        self.scheme = scheme

    def available(self, dyn) -> bool:
        return dyn.kernel is not None

    def runner(self):
        """(the run class, its warm_up) of this scheme (compiled.py's docstring)."""
        if self.scheme == "stiff":
            from . import stiff
            return stiff.StiffRun, stiff.warm_up
        from . import compiled
        return compiled.CompiledRun, compiled.warm_up

    def integrate(self, dyn, ctx: RunContext) -> Integration:
        from . import compiled
        sc = ctx.scenario
        messages = []
        rtol = float(sc.rtol)
        if rtol < compiled.RTOL_FLOOR:      # as solve_ivp does (with a warning)
            messages.append(f"rtol {rtol:g} is too small, raised to {compiled.RTOL_FLOOR:g}")
            rtol = compiled.RTOL_FLOOR
        if ctx.progress is not None:
            ctx.progress(compiled.Progress("compile", 0.0, sc.duration, 0, 0, 0, 0.0))
        run_type, warm_up = self.runner()
        spent, fresh = warm_up(dyn, ctx.enc, ctx.y0)
        if ctx.progress is not None:
            ctx.progress(compiled.Progress("compile", 0.0, sc.duration, 0, 0, 0, spent,
                                           "compiled" if fresh else "loaded"))
        run = run_type(dyn, ctx.enc, ctx.y0, 0.0, rtol=rtol, atol=float(sc.atol),
                                   control=ctx.options.get("step_control", compiled.DEFAULT_CONTROL),
                                   limits=compiled.Limits.of(dyn.model, "energy" in dyn.conserves),
                                   max_steps=int(sc.max_steps), t_final=float(sc.duration))
        messages += getattr(run, "notes", [])
        Y = np.empty((len(ctx.times), len(ctx.y0)))
        Y[0] = ctx.y0

        def on_slice(p):
            ctx.clock = p.time
            if ctx.progress is not None:
                ctx.progress(p)

        t0 = _time.perf_counter()
        try:
            run.advance(ctx.edges, ctx.times, Y, progress=on_slice, duration=float(sc.duration))
        finally:
            ctx.clock = run.t
        wall = _time.perf_counter() - t0
        return Integration(Y, run.evaluations, messages + [compiled.SUCCESS_MESSAGE], self.loop, wall,
                           run.accepted, run.rejected)


class ScipyIVP:
    """scipy.integrate.solve_ivp with ``method``, one call per segment."""

    loop = "scipy"

    def __init__(self, method: str):
        self.method = method

    def available(self, dyn) -> bool:
        return True

    def integrate(self, dyn, ctx: RunContext) -> Integration:
        from scipy.integrate import solve_ivp
        sc, times, edges = ctx.scenario, ctx.times, ctx.edges
        Y = np.empty((len(times), len(ctx.y0)))
        Y[0] = ctx.y0
        filled = 1
        y = np.asarray(ctx.y0, float)
        nfev = 0
        messages = []

        def fun(t, y):
            ctx.clock = t
            return dyn.rhs(t, y)

        t0 = _time.perf_counter()
        for a, b in zip(edges[:-1], edges[1:]):
            # Profiles are right-continuous (a step or table jump takes its new value at
            # the jump time), but the last stage of the step that ends a segment at b
            # belongs to the segment before the jump: evaluate it just short of b.
            b_left = b - 1e-13 * max(1.0, abs(b))
            seg = fun if b == sc.duration else (lambda t, y, _b=b_left: fun(t if t < _b else _b, y))
            sel = np.nonzero((times > a) & (times <= b))[0]
            te = np.concatenate([times[sel], [b]]) if (not sel.size or times[sel[-1]] < b) else times[sel]
            # a run that blows up overflows inside scipy's step control: the failure is
            # reported below as one SimulationError, not as numpy warnings on stderr
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                sol = solve_ivp(seg, (a, b), y, method=self.method, t_eval=te, rtol=sc.rtol, atol=sc.atol)
            nfev += int(sol.nfev)
            if not sol.success:
                raise SimulationError(f"integration failed at t = {sol.t[-1] if len(sol.t) else a:.6g} s: "
                                      f"{sol.message}")
            if sol.message and sol.message not in messages:
                messages.append(str(sol.message))
            Y[filled:filled + sel.size] = sol.y[:, :sel.size].T
            filled += sel.size
            y = np.ascontiguousarray(sol.y[:, -1])    # a column: one kernel signature, not two
            if not np.all(np.isfinite(y)):
                raise SimulationError(f"non-finite state at t = {b:.6g} s")
            if ctx.progress is not None:
                from .compiled import Progress
                ctx.progress(Progress("integrate", float(b), float(sc.duration), 0, 0, nfev,
                                      _time.perf_counter() - t0))
        return Integration(Y, nfev, messages, self.loop, _time.perf_counter() - t0)


#: integrator name -> the integrators that can serve it, the first available wins
INTEGRATORS: dict[str, tuple] = {
    "DOP853": (CompiledDOP853(), ScipyIVP("DOP853")),
    "stiff": (CompiledDOP853("stiff"),),
    "scipy-DOP853": (ScipyIVP("DOP853"),),
    **{m: (ScipyIVP(m),) for m in ("RK45", "RK23", "Radau", "BDF", "LSODA")},
}


def choose_integrator(dyn, name: str, scenario=None, shortest_segment: float | None = None):
    """The integrator that runs ``name`` for the Dynamics ``dyn``; "auto" (with the
    fitted ``scenario``): "stiff" or "DOP853" by stiff_choice.choose, the reason in
    the integrator's ``note``."""
    note = ""
    if name == "auto" and scenario is not None:
        from .stiff_choice import choose
        name, note = choose(dyn, scenario, shortest_segment) if dyn.kernel is not None else \
            ("DOP853", "auto: DOP853 (the stiff integrator is compiled: it needs numba)")
    if name not in INTEGRATORS:
        raise ScenarioError(f"integrator: {name!r} is not one of {', '.join(['auto', *INTEGRATORS])}")
    chosen = next((i for i in INTEGRATORS[name] if i.available(dyn)), None)
    if chosen is None:
        raise ScenarioError(f"integrator: {name!r} runs compiled only and needs numba (pip install numba)")
    if note:
        chosen = copy.copy(chosen)
        chosen.note, chosen.resolved = note, name
    return chosen


def uses_compiled_loop(dyn, method: str) -> bool:
    """Whether ``method`` runs as the compiled DOP853 loop for the Dynamics ``dyn``."""
    return choose_integrator(dyn, method).loop == "compiled"


def simulate(model, scenario, *, hypotheses: str | None = None, formulation: str | None = None,
             integrator: str | None = None, progress: Callable | None = None, controller=None,
             **options) -> Trajectory:
    """Run ``scenario`` (fe2flex.simulation.scenario.Scenario) on ``model``
    (FlexModel); ``hypotheses``, ``formulation``, ``integrator`` override the
    scenario's. ``progress``: called with a compiled.Progress as the run goes
    (phase "compile" before and after loading the compiled kernels, "integrate"
    after each slice of about 0.05 s of wall time, "done" at the end, or
    "stopped" when the run raises). ``options``: the
    integrator's own (``step_control``: a compiled.StepControl). Returns the
    Trajectory at the scenario's output times. Raises SimulationError when the
    run fails or diverges, errors.Interrupted on Ctrl-C (KeyboardInterrupt).
    ``controller`` (a callable f(t, measurement) -> Command), or a [controller]
    table in the scenario: a closed loop (fe2flex.simulation.closed_loop)."""
    if controller is not None or scenario.controller is not None:
        from .closed_loop import simulate_closed_loop
        return simulate_closed_loop(model, scenario, controller, hypotheses=hypotheses, formulation=formulation,
                                    integrator=integrator, progress=progress, **options)
    sc = scenario.fitted(model)
    hyp = hypotheses or sc.hypotheses
    form = formulation or sc.formulation
    method = integrator or sc.integrator
    dyn = make_dynamics(model, sc, hypotheses=hyp, formulation=form)
    chosen = choose_integrator(dyn, method, sc)
    method = getattr(chosen, "resolved", method)        # "auto": the one it took
    times = sc.output_times
    edges = np.concatenate([[0.0], sc.breakpoints(), [sc.duration]])
    enc = encode_inputs(sc, model) if dyn.kernel is not None else None
    ctx = RunContext(sc, initial_state(dyn, sc), times, edges, enc, progress, options)
    try:
        try:
            res = chosen.integrate(dyn, ctx)
            traj = trajectory_from_states(dyn, times, res.Y, enc, res.hold)
        except BaseException:
            if progress is not None:    # a bar on a terminal ends its line before the error's
                from .compiled import Progress
                progress(Progress("stopped", float(ctx.clock), float(sc.duration), 0, 0, 0, 0.0))
            raise
    except KeyboardInterrupt:
        raise Interrupted(ctx.clock) from None
    traj.hypotheses, traj.formulation = hyp, form
    traj.n_rhs, traj.wall_time = res.nfev, res.wall
    messages = ([chosen.note] if getattr(chosen, "note", "") else []) + res.messages
    traj.info.update(integrator=method, loop=res.loop, messages=messages, n_modes=dyn.layout.N,
                     n_wheels=dyn.layout.K, rtol=sc.rtol, atol=sc.atol)
    if res.accepted is not None:
        traj.info.update(accepted_steps=res.accepted, rejected_steps=res.rejected)
    if progress is not None:
        from .compiled import Progress
        progress(Progress("done", float(times[-1]), float(sc.duration), res.accepted or 0, res.rejected or 0,
                          res.nfev, res.wall))
    return traj


def _numpy_diagnostics(dyn, times, Y) -> np.ndarray:
    """The reference route of trajectory_from_states: per sample, the motor
    torques from Dynamics.accelerations and E, P, H from the full mass matrix."""
    K = dyn.layout.K
    out = np.empty((len(times), 8 + 2 * K))
    for n, (t, y) in enumerate(zip(times, Y)):
        acc = dyn.accelerations(t, y)
        T, V = dyn.energy(y)
        P, H = dyn.momentum(y)
        out[n] = np.concatenate(([T, V], P, H, acc["gimbal_torque"], acc["spin_torque"]))
    return out


def trajectory_from_states(dyn, times: np.ndarray, Y: np.ndarray, enc=None, hold=None) -> Trajectory:
    """The Trajectory of states Y (nt, n) at ``times``, with the motor torques,
    energy, work and momenta at each sample: compiled (enc, the scenario's
    EncodedInputs, and hold, inputs held besides the profiles) on the numba
    backend, else the numpy reference."""
    lay = dyn.layout
    nt, N, K = len(times), lay.N, lay.K
    Y = np.asarray(Y, dtype=float)
    if dyn.kernel is not None and enc is not None:
        from .compiled import trajectory_diagnostics
        D = trajectory_diagnostics(dyn, enc, times, Y, hold)
    else:
        D = _numpy_diagnostics(dyn, times, Y)
    q = Y[:, lay.quaternion]
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    part = lambda name: np.array(Y[:, getattr(lay, name)])  # noqa: E731  copies, not views of Y
    return Trajectory(time=np.asarray(times, float), position=part("position"), velocity=part("velocity"),
                      quaternion=q, omega=part("omega"), eps=part("eps").reshape(nt, N),
                      eps_dot=part("eps_dot").reshape(nt, N), gimbal_angle=part("gimbal_angle").reshape(nt, K),
                      gimbal_rate=part("gimbal_rate").reshape(nt, K),
                      wheel_speed=part("wheel_speed").reshape(nt, K), gimbal_torque=D[:, 8:8 + K].copy(),
                      spin_torque=D[:, 8 + K:].copy(), energy=D[:, 0] + D[:, 1], work=part("work").reshape(nt),
                      angular_momentum=D[:, 5:8].copy(), linear_momentum=D[:, 2:5].copy(),
                      kinetic_energy=D[:, 0].copy())
