"""A run that diverges stops in bounded time with one line naming what crossed
which limit (fe2flex.simulation.compiled, Limits); Ctrl-C stops the compiled loop
within a slice; the progress callback sees the run; a segment with held inputs
integrated from Python is the same run as the equivalent input profile."""
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fe2flex.cli.exit_codes import EXIT_INTERRUPTED
from fe2flex.dynamics import numba_available
from fe2flex.errors import Interrupted, SimulationError
from fe2flex.simulation.compiled import TIP_SPEED_LIMIT, CompiledRun, Limits
from fe2flex.simulation.inputs import encode_inputs
from fe2flex.simulation.run import initial_state, make_dynamics, simulate
from fe2flex.simulation.stiff import StiffRun
from fe2flex.simulation.scenario import scenario_from_text

from cli_helpers import assert_one_line_error, run
from test_simulation_conservation import vscmg_model

pytestmark = pytest.mark.skipif(not numba_available(), reason="numba not installed")
ROOT = Path(__file__).resolve().parents[1]

GIMBAL_TORQUE = """
[simulation]
duration = 60.0
[initial]
wheel_speed = [100.0, 100.0, 100.0, 100.0]
[[input]]
wheel = 0
axis = "gimbal"
kind = "torque"
value = {torque}
"""


def test_limits_are_the_rates_that_move_a_point_at_the_radius_of_gyration_at_the_tip_speed():
    model = vscmg_model()
    lim = Limits.of(model)
    J = model.inertia_about_com
    r = math.sqrt(np.trace(J) / (2 * model.mass))           # sum of principal moments = 2 int r^2 dm
    assert lim.radius == pytest.approx(r, rel=1e-14)
    assert lim.omega == pytest.approx(TIP_SPEED_LIMIT / r, rel=1e-14)
    w = model.wheels
    np.testing.assert_allclose(lim.spin, TIP_SPEED_LIMIT / np.sqrt(w.Iws / w.mass), rtol=1e-14)
    np.testing.assert_allclose(lim.gimbal_rate, TIP_SPEED_LIMIT / np.sqrt(w.Yg / w.mass), rtol=1e-14)
    # eps^T m eps <= M r^2: the RMS displacement over the mass at most r
    assert lim.modal == pytest.approx(model.mass * r * r, rel=1e-14)


@pytest.mark.parametrize("torque", [1e6, 1e9])
def test_a_huge_gimbal_torque_stops_at_the_gimbal_rate_limit_within_a_millisecond(torque):
    model = vscmg_model()
    sc = scenario_from_text(GIMBAL_TORQUE.format(torque=torque))
    t0 = time.perf_counter()
    with pytest.raises(SimulationError, match="wheel 0 gimbal rate = .* exceeds") as e:
        simulate(model, sc)
    assert time.perf_counter() - t0 < 30
    # gammaddot ~ torque / Yg reaches the limit at t ~ limit Yg / torque
    t_cross = Limits.of(model).gimbal_rate[0] * model.wheels.Yg[0] / torque
    t = float(str(e.value).split("t = ")[1].split(" s")[0])
    assert 0.5 * t_cross < t < 2 * t_cross


def test_negative_stiffness_stops_when_the_modal_displacement_exceeds_the_radius_of_gyration():
    model = vscmg_model()
    model = replace(model, modal_stiffness=-model.modal_stiffness)     # each mode grows as e^(w t)
    sc = scenario_from_text("[simulation]\nduration = 1e4\n[initial]\neps = [1e-3, 0.0, 0.0, 0.0]\n")
    with pytest.raises(SimulationError, match="modal amplitude: the RMS displacement .* exceeds the radius"):
        simulate(model, sc)


@pytest.mark.parametrize("integrator", ["DOP853", "stiff"])
@pytest.mark.parametrize("omega", [1e300, 1e5])
def test_an_initial_rate_beyond_the_limit_is_refused_before_the_first_step_with_its_value(omega, integrator):
    # 1e300 rad/s: its square overflows, every step was rejected and, at t = 0, none
    # was ever too small against the spacing of t: the run went on until max_steps
    # (QA: over 100 s on the bus); 1e5 rad/s is finite but beyond the tip-speed limit.
    # The message gives the number (|omega| by a scaled hypot), not the inf of its square.
    # "stiff" took its linear part from f(y0) first, and numpy's eigh raised LinAlgError
    model = vscmg_model()
    sc = scenario_from_text(f"[simulation]\nduration = 10\nmax_steps = 100000\n[initial]\nomega = [{omega}, 0, 0]\n")
    want = "the state at t = 0 s is already beyond a limit: |omega| = " + f"{omega:.4g} rad/s exceeds"
    with pytest.raises(SimulationError, match=re.escape(want)):
        simulate(model, sc, integrator=integrator)


def test_an_initial_modal_amplitude_whose_square_overflows_is_refused_with_its_value():
    # eps^T m eps of eps = 1e200 overflows; sqrt(eps^T m eps / M) is the number
    model = vscmg_model()
    sc = scenario_from_text("[simulation]\nduration = 10\n[initial]\neps = [1e200, 0, 0, 0]\n")
    rms = 1e200 * math.sqrt(model.modal_mass[0, 0] / model.mass)
    with pytest.raises(SimulationError, match=re.escape(f"sqrt(eps^T m eps / M) = {rms:.4g} m exceeds")):
        simulate(model, sc)


def _bare_run(model, text, run_type=CompiledRun):
    """A run_type (CompiledRun or StiffRun) of the scenario text without limits (none
    refuses the state first: what the loop itself does with it), its output times
    and their array."""
    sc = scenario_from_text(text).fitted(model)
    dyn = make_dynamics(model, sc)
    y0 = initial_state(dyn, sc)
    run = run_type(dyn, encode_inputs(sc, model), y0, 0.0, rtol=sc.rtol, atol=sc.atol, limits=None,
                   max_steps=int(sc.max_steps), t_final=sc.duration)
    return run, sc.output_times, np.empty((len(sc.output_times), len(y0)))


@pytest.mark.parametrize("run_type", [CompiledRun, StiffRun])
def test_a_state_whose_derivative_overflows_stops_before_its_first_step(run_type):
    # omega = 1e300 rad/s: omega x J omega overflows, f(y0) is NaN. The loop took a
    # starting step of NaN from it, which no size test ever stopped (every comparison
    # with NaN is false): 100000 rejected steps until max_steps, 1.2 million
    # evaluations. Now the slope that starts a segment is checked: one evaluation.
    run, times, Y = _bare_run(vscmg_model(zeta=0.02), "[simulation]\nduration = 10\nmax_steps = 100000\n"
                                                       "[initial]\nomega = [1e300, 0, 0]\n", run_type)
    with pytest.raises(SimulationError, match=r"^non-finite state derivative at t = 0 s"):
        run.advance(np.array([0.0, 10.0]), times, Y)
    assert run.accepted + run.rejected == 0


#: the gimbal torque from t = 1 s on, for 3 s
TORQUE_JUMP = GIMBAL_TORQUE.replace("duration = 60.0", "duration = 3.0").replace(
    "value = {torque}", 'profile = "step"\ntime = 1.0\nafter = {torque}')


@pytest.mark.parametrize("integrator", ["DOP853", "stiff"])
def test_a_step_whose_stages_overflow_is_retried_shorter_until_a_limit_stops_the_run(integrator):
    # a gimbal torque of 1e20 N m from t = 1 s: the step carried over the jump (~1 s)
    # overflows (its error is not finite); shorter ones are finite, and the first
    # taken already spins the body beyond its rate limit, which is what is said
    with pytest.raises(SimulationError, match=r"^diverging at t = 1 s: \|omega\| = .* exceeds"):
        simulate(vscmg_model(zeta=0.02), scenario_from_text(TORQUE_JUMP.format(torque=1e20)), integrator=integrator)


@pytest.mark.parametrize("integrator", ["DOP853", "stiff"])
def test_a_torque_that_overflows_every_trial_step_stops_where_it_starts(integrator):
    # 1e40 N m from t = 1 s: the right-hand side is finite at the jump, every trial
    # step from there overflows inside; they shrink by 5 each down to 1e-14 of the
    # time scale (1 s here): at most log5(2 s / 1e-14 s) + 1 = 22 rejected trials, where
    # it said "Required step size is less than spacing between numbers"
    seen = []
    t0 = time.perf_counter()
    with pytest.raises(SimulationError, match=r"^non-finite trial steps at t = 1 s: every step tried from there "
                                              r"overflowed, down to .* s \(the run is diverging\)"):
        simulate(vscmg_model(zeta=0.02), scenario_from_text(TORQUE_JUMP.format(torque=1e40)), integrator=integrator,
                 progress=seen.append)
    assert time.perf_counter() - t0 < 30
    last = [p for p in seen if p.phase == "integrate"][-1]
    assert last.time == 1.0 and last.rejected <= math.ceil(math.log(2.0 / 1e-14, 5)) + 1


def test_max_steps_bounds_the_cost_of_a_run():
    model = vscmg_model()
    sc = scenario_from_text("[simulation]\nduration = 100\nmax_steps = 50\n[initial]\nomega = [0.1, 0.2, 0.3]\n")
    with pytest.raises(SimulationError, match=r"after 50 steps \(\[simulation\].max_steps"):
        simulate(model, sc)


@pytest.mark.parametrize("text, fragments", [
    (GIMBAL_TORQUE.format(torque=1e9), ("diverging at t = ", "gimbal rate")),
    (TORQUE_JUMP.format(torque=1e40), ("non-finite trial steps at t = 1 s", "(the run is diverging)"))])
def test_a_diverging_run_is_one_line_and_exit_1_at_the_command_line(tmp_path, text, fragments):
    model = tmp_path / "p.h5"
    assert run("build", ROOT / "sample_meshes" / "vscmg_pyramid.toml", "-o", model, "-q").exit_code == 0
    sc = tmp_path / "t.toml"
    sc.write_text(text)
    states = tmp_path / "s.h5"
    t0 = time.perf_counter()
    assert_one_line_error(run("simulate", model, "-s", sc, "--states", states), *fragments)
    assert time.perf_counter() - t0 < 60
    assert not states.exists()


def test_progress_sees_the_compile_phase_every_slice_and_the_end():
    model = vscmg_model()
    seen = []
    traj = simulate(model, scenario_from_text("[simulation]\nduration = 20\n[initial]\nomega = [0.1, 0.2, 0.3]\n"),
                    progress=seen.append)
    phases = [p.phase for p in seen]
    assert phases[:2] == ["compile", "compile"] and seen[1].note in ("compiled", "loaded")
    assert phases[-1] == "done" and set(phases[2:-1]) == {"integrate"}
    times = [p.time for p in seen if p.phase == "integrate"]
    assert times == sorted(times) and times[-1] == 20.0
    assert seen[-1].steps == traj.info["accepted_steps"] and seen[-1].evaluations == traj.n_rhs


def test_ctrl_c_interrupts_the_compiled_loop_within_a_slice():
    model = vscmg_model()
    sc = scenario_from_text("[simulation]\nduration = 1e7\noutput_step = 1e3\n[initial]\nomega = [0.1, 0.2, 0.3]\n")
    sent = []
    armed = []

    def kill_soon(p):
        if p.phase == "integrate" and not armed:        # one signal, 0.3 s into the loop
            armed.append(True)

            def fire():
                sent.append(time.perf_counter())
                os.kill(os.getpid(), signal.SIGINT)
            threading.Timer(0.3, fire).start()

    with pytest.raises(Interrupted) as e:
        simulate(model, sc, progress=kill_soon)
    assert time.perf_counter() - sent[0] < 0.5
    assert 0 < e.value.time < 1e7 and "interrupted at t = " in str(e.value)


def _read_pty(fd, timeout: float) -> bytes:
    """What the terminal fd has to read within timeout s (b"" once its other end closed)."""
    import select
    r, _, _ = select.select([fd], [], [], timeout)
    if not r:
        return b""
    try:
        return os.read(fd, 65536)
    except OSError:                 # EIO: the process and its end of the terminal are gone
        return b""


def test_sigint_to_a_command_line_run_exits_130_within_half_a_second_with_one_line(tmp_path):
    """SIGINT to `fe2flex simulate` in a subprocess while it integrates: the
    process has exited (waitpid returned) with 130 within 0.5 s of the signal,
    the last line on stderr is `fe2flex: interrupted at t = ... s` on a line of
    its own (after the progress bar), and nothing was written. stderr is a
    terminal, so that the progress bar, drawn after 2 s of integration, says
    when the run is integrating (however long imports and loading the kernels
    took on a loaded machine)."""
    import pty
    model = tmp_path / "p.h5"
    assert run("build", ROOT / "sample_meshes" / "vscmg_pyramid.toml", "-o", model, "-q").exit_code == 0
    sc = tmp_path / "long.toml"
    sc.write_text("[simulation]\nduration = 1e7\noutput_step = 1e3\n[initial]\nomega = [0.1, 0.0, 0.0]\n"
                  "wheel_speed = [100.0, 100.0, 100.0, 100.0]\n")
    states = tmp_path / "s.h5"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    master, slave = pty.openpty()
    p = subprocess.Popen([sys.executable, "-m", "fe2flex.cli.main", "simulate", str(model), "-s", str(sc),
                          "--states", str(states)], stdout=subprocess.PIPE, stderr=slave, env=env, cwd=tmp_path)
    os.close(slave)
    try:
        seen = b""
        deadline = time.monotonic() + 300
        while b" steps (" not in seen:                    # the bar: integrating
            assert p.poll() is None and time.monotonic() < deadline, seen.decode(errors="replace")
            seen += _read_pty(master, 1.0)
        t0 = time.perf_counter()
        p.send_signal(signal.SIGINT)
        p.wait(timeout=60)
        latency = time.perf_counter() - t0
        while chunk := _read_pty(master, 0.5):
            seen += chunk
    finally:
        os.close(master)
        if p.poll() is None:
            p.kill()
    lines = [x for x in seen.decode().replace("\r\n", "\n").split("\n") if x.strip()]
    assert lines[-1].startswith("fe2flex: interrupted at t = ") and lines[-1].endswith(" s"), lines[-3:]
    assert sum("interrupted" in x for x in lines) == 1 and not p.stdout.read().strip()
    assert p.returncode == EXIT_INTERRUPTED
    assert latency < 0.5, latency
    assert sorted(x.name for x in tmp_path.iterdir()) == ["long.toml", "p.h5"]


def test_segments_with_held_inputs_from_python_are_the_run_of_the_equivalent_profile():
    """The closed-loop use of CompiledRun: a gimbal torque held over 0.1 s
    periods, the integrator restarting at each, against the same torque as a
    table profile with jumps at the period ends."""
    model = vscmg_model()
    values = [0.02, -0.01, 0.03, 0.0, -0.02]
    times = []
    vals = []
    for k, v in enumerate(values):
        times += [0.1 * k, 0.1 * (k + 1)]
        vals += [v, v]
    base = "[simulation]\nduration = 0.5\noutput_step = 0.05\nrtol = 1e-11\n[initial]\nomega = [0.05, 0.0, 0.02]\n"
    profile = base + ('[[input]]\nwheel = 0\naxis = "gimbal"\nkind = "torque"\nprofile = "table"\n'
                      f"times = {times}\nvalues = {vals}\n")
    ref = simulate(model, scenario_from_text(profile))
    sc = scenario_from_text(base + '[[input]]\nwheel = 0\naxis = "gimbal"\nkind = "torque"\nvalue = 0.0\n')
    sc = sc.fitted(model)
    dyn = make_dynamics(model, sc)
    enc = encode_inputs(sc, model)
    y0 = initial_state(dyn, sc)
    loop = CompiledRun(dyn, enc, y0, 0.0, rtol=sc.rtol, atol=sc.atol, t_final=sc.duration)
    out_t = sc.output_times
    Y = np.empty((len(out_t), len(y0)))
    Y[0] = y0
    for k, v in enumerate(values):
        u = np.zeros(enc.size)
        u[0] = v                                  # gimbal 0's torque slot
        loop.hold(u)
        loop.advance(np.array([0.1 * k, 0.1 * (k + 1)]), out_t, Y)
    assert loop.t == pytest.approx(0.5)
    np.testing.assert_allclose(Y[:, dyn.layout.omega], ref.omega, rtol=0, atol=1e-9 * np.max(np.abs(ref.omega)))
    np.testing.assert_allclose(Y[:, dyn.layout.gimbal_rate], ref.gimbal_rate, rtol=0, atol=1e-9)
