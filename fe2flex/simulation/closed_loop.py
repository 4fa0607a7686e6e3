"""Closed-loop runs: a sampled controller in the loop of the non-linear dynamics.

At t_k = k period the controller reads the state (with the [controller] table's
measurement noise) and returns a Command (fe2flex.control.controller); the
command is held constant (zero-order hold) until t_k+1, and the integrator
restarts at every sample (its inputs jump there). Three drivers, one semantics:

- the built-in controller on the numba backend: the controller compiled
  (fe2flex.control.kernels) and run inside the compiled loop at the samples,
  Python coming back only between slices (closed_loop_compiled.py);
- a Python controller (or control_loop="python") on the numba backend: each
  sample period one compiled.CompiledRun.advance with the command as its held
  input vector, the controller called from Python once per period;
- elsewhere: solve_ivp over each period.

The measurement noise is drawn for the whole run before it starts (Sensor), so
every driver reads the same numbers.

How a command enters: the axes the controller drives are given a constant-zero
[[input]] of the command's kind (so the drive and the compiled input encoding
know them; fe2flex.simulation.inputs), and the command is the held vector u
added to the profiles (the compiled kernels' layout, fe2flex.dynamics.inputs.
input_starts). An [[input]] of the scenario may not drive the same axis.
"""
from __future__ import annotations

import time as _time
from dataclasses import replace

import numpy as np

from ..control.controller import AttitudeController, Command, Drive, Measurement
from ..dynamics import Dynamics, Loads, WheelDrive
from ..dynamics.inputs import input_starts
from ..dynamics.kinematics import quaternion_product
from ..errors import Interrupted, ParameterError, ScenarioError, SimulationError
from .diagnostics import linear_range
from .inputs import encode_inputs, make_drive, make_loads
from .profiles import Constant
from .run import RunContext, ScipyIVP, choose_integrator, initial_state, trajectory_from_states
from .scenario import InputSpec, parse_scenario
from .studies import attitude_error
from .trajectory import ControlLog


def controller_config(scenario) -> dict:
    """The scenario's [controller] table with its defaults (the defaults alone,
    law "none", when the scenario has no such table)."""
    if scenario.controller is not None:
        return scenario.controller
    cfg = parse_scenario({"controller": {}}).controller
    cfg["law"] = "none"
    return cfg


def python_drive(model, cfg: dict) -> Drive:
    """What a Python controller drives: every gimbal that can move and every spin
    that can change speed, by [controller].gimbal_command / spin_command, and the
    external torque and force."""
    kinds = model.wheels.kind
    gm = cfg["gimbal_command"] if cfg["gimbal_command"] != "none" else None
    sm = cfg["spin_command"] if cfg["spin_command"] != "none" else None
    return Drive(tuple(None if k == "rw" else gm for k in kinds), tuple(None if k == "cmg" else sm for k in kinds),
                 torque=True, force=True)


def command_scenario(sc, drive: Drive):
    """The fitted scenario with a constant-zero [[input]] on every axis the
    controller drives (module docstring); ScenarioError when one is already driven."""
    taken = {(i.wheel, i.axis): i.number for i in sc.inputs if i.target == "wheel"}
    extra, n = [], len(sc.inputs)
    for axis, modes in (("gimbal", drive.gimbal_mode), ("spin", drive.spin_mode)):
        for j, mode in enumerate(modes):
            if mode is None:
                continue
            if (j, axis) in taken:
                raise ScenarioError(f"[controller]: wheel {j} {axis} is driven by the controller and by "
                                    f"[[input]] #{taken[(j, axis)]}")
            n += 1
            units = "N m" if mode == "torque" else "rad/s^2"
            extra.append(InputSpec(number=n, target="wheel", profile=Constant(0.0), units=units, wheel=j,
                                   axis=axis, kind=mode))
    for load, on, units in (("torque", drive.torque, "N m"), ("force", drive.force, "N")):
        if on:
            for a in range(3):
                n += 1
                extra.append(InputSpec(number=n, target="load", profile=Constant(0.0), units=units, load=load,
                                       direction=np.eye(3)[a]))
    return replace(sc, inputs=sc.inputs + tuple(extra))


def controlled_scenario(model, sc):
    """The fitted scenario ``sc`` as its [controller] table drives the model: the
    axes the built-in controller steers (or, with law = 'none', the axes a Python
    controller commands by gimbal_command / spin_command) given the constant-zero
    inputs of command_scenario; ``sc`` itself without a [controller] table. The
    plant a controller commands, for linearize --about (fe2flex.control)."""
    if sc.controller is None:
        return sc
    cfg = controller_config(sc)
    if cfg["law"] == "none":
        drive = python_drive(model, cfg)
    else:
        try:
            drive = AttitudeController(model, cfg, np.asarray(sc.initial["quaternion"], dtype=float)).drive
        except ScenarioError as e:
            raise ScenarioError(f"{sc.source}: {e}" if sc.source else str(e)) from None
    return command_scenario(sc, drive)


NOT_FINITE = "controller: a command is not finite"


def command_vector(cmd: Command, drive: Drive, K: int, N: int) -> np.ndarray:
    """The held input vector u (compiled layout) of a Command."""
    g0, s0, f0, t0, _, size = input_starts(K, N)
    u = np.zeros(size)
    for values, modes, start, name in ((cmd.gimbal, drive.gimbal_mode, g0, "gimbal"),
                                       (cmd.spin, drive.spin_mode, s0, "spin")):
        if values is None:
            continue
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.shape != (K,):
            raise ScenarioError(f"controller: command.{name} has {v.size} values, expected K = {K}")
        for j, mode in enumerate(modes):
            if mode is not None:
                u[start + j] = v[j]
    for values, on, start, name in ((cmd.torque, drive.torque, t0, "torque"), (cmd.force, drive.force, f0, "force")):
        if values is None:
            continue
        if not on:
            raise ScenarioError(f"controller: command.{name} given, but the loop does not drive the external {name}")
        u[start:start + 3] = np.asarray(values, dtype=float).reshape(3)
    if not np.all(np.isfinite(u)):
        raise SimulationError(NOT_FINITE)
    return u


class Sensor:
    """The measurement of a state vector: the [controller] table's Gaussian noise
    (a small rotation per body axis on the attitude; additive elsewhere), seeded.

    The noise of all ``samples`` samples is drawn up front into ``noise`` (one
    row per sample: attitude (3), omega (3), gimbal angle, gimbal rate, wheel
    speed (K each); zero where a deviation is 0), in the order the samples would
    draw it one at a time (numpy's Generator, seed [controller].seed), so the
    Python driver and the compiled loop read the same numbers."""

    PARTS = ("omega", "gimbal_angle", "gimbal_rate", "wheel_speed")

    def __init__(self, layout, cfg: dict, samples: int):
        self.lay = layout
        sd = {k: float(cfg[f"noise_{k}"]) for k in ("attitude", "rate", "gimbal_angle", "gimbal_rate",
                                                      "wheel_speed")}
        K = layout.K
        scale = np.concatenate([np.full(n, sd[k]) for k, n in (("attitude", 3), ("rate", 3), ("gimbal_angle", K),
                                                                 ("gimbal_rate", K), ("wheel_speed", K))])
        drawn = scale > 0
        self.noise = np.zeros((samples, scale.size))
        rng = np.random.default_rng(int(cfg["seed"]))
        # row by row the stream a draw per sample and part would take (0 + sd z: exactly sd z)
        self.noise[:, drawn] = rng.standard_normal((samples, int(drawn.sum()))) * scale[drawn]
        self.attitude = sd["attitude"] > 0
        cols = (slice(3, 6), slice(6, 6 + K), slice(6 + K, 6 + 2 * K), slice(6 + 2 * K, 6 + 3 * K))
        self.slices = [(getattr(layout, name), c) for name, c in zip(self.PARTS, cols)]

    def __call__(self, k: int, t: float, y: np.ndarray) -> Measurement:
        """The measurement at sample k (time t s) of the state y."""
        row = self.noise[k]
        q = y[self.lay.quaternion]
        q = q / np.sqrt(q @ q)
        if self.attitude:
            v = 0.5 * row[0:3]
            q = quaternion_product(q, np.concatenate([[np.sqrt(max(0.0, 1.0 - v @ v))], v]))
        return Measurement(t, q, *(y[sl] + row[cols] for sl, cols in self.slices))


def sample_times(duration: float, period: float) -> np.ndarray:
    """t_0 = 0, t_1, ... the control samples before ``duration``, then duration."""
    n = int(np.ceil(duration / period - 1e-9))
    t = np.minimum(np.arange(n + 1) * period, duration)
    t[-1] = duration
    return t


def sample_edges(ts: np.ndarray, breakpoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(edges, offsets): the period [ts[k], ts[k+1]] is integrated through the
    segments of edges[offsets[k]:offsets[k+1] + 1], its ends and the input
    breakpoints strictly inside it (the integrator restarts at each)."""
    bps = np.asarray(breakpoints, dtype=float)
    edges = np.union1d(ts, bps[(bps > ts[0]) & (bps < ts[-1])])
    return edges, np.searchsorted(edges, ts).astype(np.int64)


def control_failure(singular: bool, t: float) -> str:
    """The message of a controller that fails at t s: a steering law's 3x3
    system singular, or else a command not finite."""
    if singular:
        return f"controller at t = {t:.6g} s: the steering law's 3x3 system is singular"
    return NOT_FINITE


#: how a closed loop runs: "compiled" (the built-in controller inside the
#: compiled loop, closed_loop_compiled.py) or "python" (the controller called
#: from Python at each sample, the loop compiled or not)
CONTROL_LOOPS = ("compiled", "python")


def simulate_closed_loop(model, scenario, controller=None, *, hypotheses: str | None = None,
                         formulation: str | None = None, integrator: str | None = None, progress=None,
                         control_loop: str | None = None, **options):
    """Run ``scenario`` on ``model`` with a controller in the loop (module
    docstring): ``controller`` a callable f(t, Measurement) -> Command (or dict),
    optionally with a ``drive`` attribute (controller.Drive) saying which axes it
    drives; None: the built-in controller of the scenario's [controller] table.
    control_loop (CONTROL_LOOPS): None for "compiled" where it can be (the
    built-in controller on the compiled DOP853), else "python". Returns the
    Trajectory with ``control`` (trajectory.ControlLog) and ``info["control"]``
    (control_summary)."""
    if control_loop not in (None, *CONTROL_LOOPS):
        raise ParameterError("control_loop", f"{control_loop!r} is not one of {', '.join(CONTROL_LOOPS)}")
    sc = scenario.fitted(model)
    cfg = controller_config(sc)
    q0 = np.asarray(sc.initial["quaternion"], dtype=float)
    builtin = controller is None
    if builtin:
        if cfg["law"] == "none":
            raise ScenarioError(f"{sc.source or 'scenario'}: [controller].law = 'none' needs a Python controller: "
                                "fe2flex.simulate(model, scenario, controller=f)")
        try:
            controller = AttitudeController(model, cfg, q0)
        except ScenarioError as e:
            raise ScenarioError(f"{sc.source}: {e}" if sc.source else str(e)) from None
        drive = controller.drive
    else:
        drive = getattr(controller, "drive", None) or python_drive(model, cfg)
    sc2 = command_scenario(sc, drive)
    hyp, form = hypotheses or sc.hypotheses, formulation or sc.formulation
    method = integrator or sc.integrator
    K, N = model.n_wheels, model.n_modes
    dyn = _dynamics(model, sc2, hyp, form)
    chosen = choose_integrator(dyn, method, sc2, float(cfg["period"]))
    method = getattr(chosen, "resolved", method)        # "auto": the one it took
    compiled_loop = chosen.loop == "compiled"
    dop853 = compiled_loop and getattr(chosen, "scheme", "DOP853") == "DOP853"   # not the stiff scheme
    in_compiled = builtin and dop853 and control_loop != "python"
    if control_loop == "compiled" and not in_compiled:
        name = getattr(chosen, "scheme", method) if compiled_loop else method
        why = "a Python controller" if not builtin else f"integrator {name!r} (not the compiled DOP853)"
        raise ParameterError("control_loop", f"'compiled' runs the built-in controller on the compiled DOP853, "
                             f"not {why}")
    if not compiled_loop:
        dyn = _held_dynamics(model, sc2, hyp, form)
    times = sc.output_times
    ts = sample_times(sc.duration, float(cfg["period"]))
    edges, offsets = sample_edges(ts, sc2.breakpoints())
    y0 = initial_state(dyn, sc2)
    enc = encode_inputs(sc2, model) if compiled_loop else None
    nc, nu = len(ts) - 1, 2 * K + 6 + N
    sensor = Sensor(dyn.layout, cfg, nc)
    target = np.asarray(cfg["target"], dtype=float)
    nan = lambda *shape: np.full(shape, np.nan)  # noqa: E731
    log = ControlLog(time=ts[:-1].copy(), commanded_torque=nan(nc, 3), delivered_torque=nan(nc, 3),
                     reference=nan(nc, 4), pointing_error=nan(nc), singularity=nan(nc),
                     saturated=np.zeros((nc, 3), dtype=np.int8), command=np.zeros((nc, nu)))
    Y = np.empty((len(times), len(y0)))
    Y[0] = y0
    clock = {"t": 0.0, "controller": None if in_compiled else 0.0}
    if in_compiled:
        stepper = _compiled_loop(dyn, enc, y0, sc2, options, controller, sensor, progress, chosen)
    else:
        stepper = (_CompiledStepper(dyn, enc, y0, sc2, options, chosen, progress) if compiled_loop
                   else _ScipyStepper(dyn, sc2, chosen))
    t_start = _time.perf_counter()
    try:
        if in_compiled:
            _run_compiled(stepper, ts, edges, offsets, sensor, times, Y, log, progress, sc.duration, t_start)
        else:
            y = y0
            for k in range(nc):
                a, b = float(ts[k]), float(ts[k + 1])
                c0 = _time.perf_counter()
                try:
                    cmd = Command.of(controller(a, sensor(k, a, y)))
                except np.linalg.LinAlgError:
                    if not builtin:                 # a user's own: theirs to read
                        raise
                    raise SimulationError(control_failure(True, a)) from None
                u = command_vector(cmd, drive, K, N)
                clock["controller"] += _time.perf_counter() - c0
                _record(log, k, cmd, u, y, dyn.layout, target)
                y = stepper.step(u, edges[offsets[k]:offsets[k + 1] + 1], times, Y, y)
                clock["t"] = b
                if progress is not None:
                    progress_report(progress, stepper, b, sc.duration, t_start)
    except KeyboardInterrupt:
        raise Interrupted(stepper.run.t if in_compiled else clock["t"]) from None
    wall = _time.perf_counter() - t_start
    U = log.command
    k_of = np.clip(np.searchsorted(ts[:-1], times, side="right") - 1, 0, len(U) - 1)
    hold = U[k_of]
    if compiled_loop:
        traj = trajectory_from_states(dyn, times, Y, enc, hold)
    else:
        dyn.held_table(ts[:-1], U)
        traj = trajectory_from_states(dyn, times, Y)
    traj.hypotheses, traj.formulation = hyp, form
    traj.n_rhs, traj.wall_time = stepper.evaluations, wall
    traj.info.update(integrator=method, loop=chosen.loop, messages=stepper.messages, n_modes=N, n_wheels=K,
                     rtol=sc.rtol, atol=sc.atol, control_loop="compiled" if in_compiled else "python",
                     controller_wall_time=clock["controller"])
    if stepper.accepted is not None:
        traj.info.update(accepted_steps=stepper.accepted, rejected_steps=stepper.rejected)
    traj.control = log
    traj.info["control"] = control_summary(traj, model, cfg, controller if builtin else None)
    if progress is not None:
        from .compiled import Progress
        progress(Progress("done", float(times[-1]), float(sc.duration), stepper.accepted or 0,
                          stepper.rejected or 0, stepper.evaluations, wall))
    return traj


def _compiled_loop(dyn, enc, y0, sc, options, controller, sensor, progress, chosen):
    """The CompiledClosedLoop of the built-in ``controller``, its kernels loaded
    (the compile phase reported to ``progress`` as an open-loop run's)."""
    from ..control.kernels import controller_state, pack_controller
    from .closed_loop_compiled import CompiledClosedLoop
    loop = CompiledClosedLoop(dyn, enc, y0, sc, options, pack_controller(controller, dyn.layout.N, sensor.attitude),
                              controller_state(controller))
    loop.messages += [chosen.note] if getattr(chosen, "note", "") else []
    _warm(loop.warm_up, progress, sc.duration)
    return loop


def _warm(warm_up, progress, duration) -> None:
    """warm_up() -> (seconds, compiled?), reported to ``progress`` as the compile
    phase (before and after: run.CompiledDOP853's)."""
    from .compiled import Progress
    if progress is not None:
        progress(Progress("compile", 0.0, duration, 0, 0, 0, 0.0))
    spent, fresh = warm_up()
    if progress is not None:
        progress(Progress("compile", 0.0, duration, 0, 0, 0, spent, "compiled" if fresh else "loaded"))


def _run_compiled(loop, ts, edges, offsets, sensor, times, Y, log, progress, duration, t_start) -> None:
    """loop.run_all, its record unpacked into the ControlLog ``log``."""
    from ..control import kernels as kc
    rec = np.empty((len(ts) - 1, kc.REC_SIZE))
    on_slice = None if progress is None else (lambda r: progress_report(progress, r, r.t, duration, t_start))
    loop.run_all(ts, edges, offsets, sensor.noise, times, Y, rec, log.command, on_slice)
    log.commanded_torque[:] = rec[:, kc.REC_COMMANDED:kc.REC_COMMANDED + 3]
    log.delivered_torque[:] = rec[:, kc.REC_DELIVERED:kc.REC_DELIVERED + 3]
    log.reference[:] = rec[:, kc.REC_REFERENCE:kc.REC_REFERENCE + 4]
    log.pointing_error[:] = rec[:, kc.REC_ERROR]
    log.singularity[:] = rec[:, kc.REC_SINGULARITY]
    log.saturated[:] = rec[:, kc.REC_SATURATED:kc.REC_SATURATED + 3] != 0


def _record(log: ControlLog, k: int, cmd: Command, u, y, lay, target) -> None:
    """Row k of the record (what the controller did not say stays NaN)."""
    ref = target if cmd.reference is None else np.asarray(cmd.reference, dtype=float)
    if cmd.reference is not None:
        log.reference[k] = ref
    if cmd.commanded_torque is not None:
        log.commanded_torque[k] = cmd.commanded_torque
    if cmd.delivered_torque is not None:
        log.delivered_torque[k] = cmd.delivered_torque
    q = y[lay.quaternion]
    d = quaternion_product(np.array([ref[0], -ref[1], -ref[2], -ref[3]]), q / np.sqrt(q @ q))
    log.pointing_error[k] = 2.0 * np.arctan2(np.sqrt(d[1] ** 2 + d[2] ** 2 + d[3] ** 2), abs(d[0]))
    log.singularity[k] = cmd.singularity
    for i, name in enumerate(ControlLog.SATURATIONS):
        log.saturated[k, i] = name in cmd.saturated
    log.command[k] = u


def progress_report(progress, stepper, t, duration, t_start) -> None:
    from .compiled import Progress
    progress(Progress("integrate", t, duration, stepper.accepted or 0, stepper.rejected or 0, stepper.evaluations,
                      _time.perf_counter() - t_start))


def _dynamics(model, sc, hyp, form) -> Dynamics:
    return Dynamics(model, drive=make_drive(sc, model), loads=make_loads(sc, model), hypotheses=hyp,
                    formulation=form)


class _HeldDynamics(Dynamics):
    """The numpy route's Dynamics: the scenario's profiles plus the command held
    at time t (the current one while integrating; afterwards, for the
    diagnostics, the one of t's sample, right-continuous)."""

    def set_held(self, u):
        self.u_now, self.table = np.asarray(u, dtype=float), None

    def held_table(self, ts, U):
        self.table = (np.asarray(ts), np.asarray(U))

    def held(self, t):
        if self.table is None:
            return self.u_now
        ts, U = self.table
        return U[min(max(int(np.searchsorted(ts, t, side="right")) - 1, 0), len(U) - 1)]


def _held_dynamics(model, sc, hyp, form) -> _HeldDynamics:
    base_drive, base_loads = make_drive(sc, model), make_loads(sc, model)
    K, N = model.n_wheels, model.n_modes
    g0, s0, f0, t0, q0, _ = input_starts(K, N)
    box = {}

    def drive_inputs(t, y):
        gv, sv = base_drive(t, y)
        u = box["dyn"].held(t)
        return gv + u[g0:g0 + K], sv + u[s0:s0 + K]

    def load_inputs(t, y):
        ld = base_loads(t, y, N) if base_loads is not None else None
        f, g, Q = ld if ld is not None else (np.zeros(3), np.zeros(3), np.zeros(N))
        u = box["dyn"].held(t)
        return f + u[f0:f0 + 3], g + u[t0:t0 + 3], Q + u[q0:q0 + N]

    drive = WheelDrive(base_drive.gimbal_mode, base_drive.spin_mode, drive_inputs) if base_drive is not None else None
    dyn = _HeldDynamics(model, drive=drive, loads=Loads(load_inputs), hypotheses=hyp, formulation=form,
                        backend="numpy")
    box["dyn"] = dyn
    dyn.set_held(np.zeros(2 * K + 6 + N))
    return dyn


class _CompiledStepper:
    """One CompiledRun carried from sample to sample (compiled.py's docstring)."""

    def __init__(self, dyn, enc, y0, sc, options, chosen, progress=None):
        from . import compiled
        rtol = max(float(sc.rtol), compiled.RTOL_FLOOR)
        self.messages = [] if rtol == sc.rtol else [f"rtol {sc.rtol:g} is too small, raised to {rtol:g}"]
        run_type, warm_up = chosen.runner()      # run.CompiledDOP853: DOP853's or the stiff one's
        _warm(lambda: warm_up(dyn, enc, y0), progress, sc.duration)
        self.run = run_type(dyn, enc, y0, 0.0, rtol=rtol, atol=float(sc.atol),
                            control=options.get("step_control", compiled.DEFAULT_CONTROL),
                            limits=compiled.Limits.of(dyn.model, "energy" in dyn.conserves),
                            max_steps=int(sc.max_steps), t_final=float(sc.duration))
        self.messages += [getattr(chosen, "note", "")] if getattr(chosen, "note", "") else []
        self.success = compiled.SUCCESS_MESSAGE

    def step(self, u, edges, times, Y, y):
        self.run.hold(u)
        self.run.advance(edges, times, Y)
        return self.run.y

    @property
    def evaluations(self):
        return self.run.evaluations

    @property
    def accepted(self):
        return self.run.accepted

    @property
    def rejected(self):
        return self.run.rejected


class _ScipyStepper:
    """solve_ivp over each sample period (run.ScipyIVP on one period at a time)."""

    def __init__(self, dyn, sc, ivp: ScipyIVP):
        self.dyn, self.sc, self.ivp = dyn, sc, ivp
        self.evaluations, self.accepted, self.rejected = 0, None, None
        self.messages = []

    def step(self, u, edges, times, Y, y):
        self.dyn.set_held(u)
        a, b = float(edges[0]), float(edges[-1])
        inner = times[(times > a) & (times <= b)]
        sub = np.concatenate([[a], inner, [b] if (not inner.size or inner[-1] < b) else []])
        ctx = RunContext(self.sc, y, sub, np.asarray(edges, float), None)
        res = self.ivp.integrate(self.dyn, ctx)
        rows = np.searchsorted(times, inner)
        Y[rows] = res.Y[1:1 + inner.size]
        self.evaluations += res.nfev
        for m in res.messages:
            if m not in self.messages:
                self.messages.append(m)
        return np.ascontiguousarray(res.Y[-1])


def control_summary(traj, model, cfg: dict, controller=None) -> dict:
    """What the closed loop achieved: the pointing error to the target at the
    output times (final; the settling time, the last time it is outside
    [controller].settling_band, None when it ends outside), the peak tracking
    error (true attitude against the reference at the control samples), the
    peak rate, the peak modal amplitude and surface displacement, the smallest
    singularity measure, and how many samples each limit acted on."""
    target = np.asarray(cfg["target"], dtype=float)
    err = attitude_error(traj.quaternion, np.broadcast_to(target, traj.quaternion.shape))
    band = float(cfg["settling_band"])
    outside = np.flatnonzero(err > band)
    if outside.size == 0:
        settling = 0.0
    elif outside[-1] == len(err) - 1:
        settling = None
    else:
        settling = float(traj.time[outside[-1] + 1])
    log = traj.control
    rate = np.linalg.norm(traj.omega, axis=1)
    lr = linear_range(traj, model)
    sing = log.singularity[np.isfinite(log.singularity)]
    out = {"samples": int(log.time.size), "period": float(cfg["period"]),
           "steering": getattr(controller, "steering_law", "python"),
           "settling_band": band, "settling_time": settling, "final_pointing_error": float(err[-1]),
           "peak_tracking_error": float(np.max(log.pointing_error)) if log.time.size else 0.0,
           "peak_rate": float(np.max(rate)),
           "peak_modal_amplitude": float(np.max(np.abs(traj.eps))) if traj.eps.size else 0.0,
           "peak_surface_displacement": None if lr is None else float(lr.max_displacement),
           "min_singularity": float(np.min(sing)) if sing.size else None,
           "saturated_samples": {n: int(log.saturated[:, i].sum()) for i, n in enumerate(ControlLog.SATURATIONS)}}
    if controller is not None and getattr(controller, "slew", None) is not None:
        out["slew_end"] = float(controller.slew.t0 + controller.slew.duration)
    return out


def format_control(summary: dict) -> str:
    """The closed loop's lines of the run summary."""
    deg = np.degrees
    st = summary["settling_time"]
    lines = [f"closed loop: {summary['samples']} samples every {summary['period']:g} s, steering "
             f"{summary['steering']}",
             f"  pointing error: final {deg(summary['final_pointing_error']):.4g} deg, peak tracking "
             f"{deg(summary['peak_tracking_error']):.4g} deg; settling into {deg(summary['settling_band']):.3g} deg: "
             + (f"{st:.4g} s" if st is not None else "not settled by the end")]
    if "slew_end" in summary:
        lines[-1] += f" (slew reference ends at {summary['slew_end']:.4g} s)"
    lines.append(f"  peak rate {summary['peak_rate']:.4g} rad/s, peak modal amplitude "
                 f"{summary['peak_modal_amplitude']:.4g}"
                 + ("" if summary["peak_surface_displacement"] is None
                    else f", peak surface displacement {summary['peak_surface_displacement']:.4g} m"))
    if summary["min_singularity"] is not None:
        lines.append(f"  singularity measure det(C C^T / h^2): smallest {summary['min_singularity']:.4g}")
    sat = {k: v for k, v in summary["saturated_samples"].items() if v}
    lines.append("  saturations: " + (", ".join(f"{k} on {v} samples" for k, v in sat.items()) if sat else "none"))
    return "\n".join(lines)
