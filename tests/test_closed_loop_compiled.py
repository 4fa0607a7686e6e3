"""The built-in controller compiled into the loop (fe2flex.control.kernels,
fe2flex.simulation.closed_loop_compiled) against the Python driver that calls
the numpy controller (attitude.py, steering.py) once per sample: the same run
to round-off for every attitude law, reference and steering law the
[controller] table has, with every limit acting and noise on every channel,
the same conservation checks and the same closed-loop report; slices that end
anywhere change nothing; Ctrl-C, bad input and failures as the Python driver."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import fe2flex
from fe2flex.cli.demo import pyramid_wheels
from fe2flex.errors import Interrupted, ParameterError, SimulationError
from fe2flex.extraction import extract
from fe2flex.model import FlexModel, WheelCluster
from fe2flex.simulation import compiled
from fe2flex.simulation.diagnostics import conservation_checks
from fe2flex.simulation.scenario import scenario_from_text

SAMPLES = Path(__file__).parents[1] / "sample_meshes"
#: 10 deg about a skew axis, [w, x, y, z]
TARGET = [float(np.cos(np.radians(5))), *(float(x) for x in np.sin(np.radians(5)) * np.array([0.36, 0.48, 0.8]))]


def rigid(kind=None):
    """A rigid 400 kg body with the four-wheel pyramid as VSCMGs, CMGs or RWs
    (None: no wheels)."""
    body = FlexModel.rigid(400.0, np.array([[300.0, 5.0, -4.0], [5.0, 250.0, 3.0], [-4.0, 3.0, 200.0]]),
                           first_moment=400.0 * np.array([0.02, -0.01, 0.03]))
    return body if kind is None else body.with_wheels(replace(pyramid_wheels(), kind=(kind,) * 4))


@pytest.fixture(scope="module")
def bus():
    model, _ = extract(SAMPLES / "calculix" / "bus_hub_clamped.frd", damping_ratio=0.005)
    return model.select_modes(range(4)).with_wheels(pyramid_wheels())


def scenario(controller: str, duration=4.0, initial="wheel_speed = [300.0, 300.0, 300.0, 300.0]"):
    return scenario_from_text(f"""
[simulation]
duration = {duration}
output_step = 0.05
rtol = 1e-10
atol = 1e-12
[initial]
{initial}
[controller]
period = 0.1
target = [{", ".join(repr(x) for x in TARGET)}]
{controller}
""")


def both(model, sc):
    """(compiled, python): the built-in controller in the compiled loop and
    called from Python, on the same compiled DOP853."""
    c = fe2flex.simulate(model, sc)
    p = fe2flex.simulate(model, sc, control_loop="python")
    assert (c.info["control_loop"], p.info["control_loop"]) == ("compiled", "python")
    return c, p


def assert_same_run(c, p, model, rtol=1e-9):
    """The two runs equal to round-off: every state, the recovered motor
    torques, the control record and report, the conservation checks (H and P,
    constant, only through these: their round-off is their whole motion)."""
    for name in ("quaternion", "omega", "eps", "eps_dot", "gimbal_angle", "gimbal_rate", "wheel_speed", "position",
                 "velocity", "work", "gimbal_torque", "spin_torque", "energy"):
        a, b = getattr(c, name), getattr(p, name)
        scale = max(float(np.max(np.abs(b))), 1e-30) if b.size else 1.0
        np.testing.assert_allclose(a, b, rtol=0, atol=rtol * scale, err_msg=name)
    for name in ("commanded_torque", "delivered_torque", "reference", "pointing_error", "singularity", "command"):
        a, b = getattr(c.control, name), getattr(p.control, name)
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        if np.all(np.isnan(b)):
            continue
        scale = max(float(np.nanmax(np.abs(b))), 1e-30)
        np.testing.assert_allclose(a, b, rtol=0, atol=rtol * scale, err_msg=name)
    np.testing.assert_array_equal(c.control.saturated, p.control.saturated)
    np.testing.assert_array_equal(c.control.time, p.control.time)
    sc_, sp = c.info["control"], p.info["control"]
    assert sc_.keys() == sp.keys()
    for k, v in sp.items():
        if isinstance(v, float):
            assert sc_[k] == pytest.approx(v, rel=1e-7, abs=1e-12), k
        else:
            assert sc_[k] == v, k
    checks = {x.label: x for x in conservation_checks(p, model, 1e-7, 1e-7)}
    for x in conservation_checks(c, model, 1e-7, 1e-7):
        assert x.passed == checks[x.label].passed, x.label
        assert abs(x.drift - checks[x.label].drift) <= rtol, x.label


NOISE = """noise_attitude = 2e-5
noise_rate = 1e-5
noise_gimbal_angle = 1e-4
noise_gimbal_rate = 1e-4
noise_wheel_speed = 0.01
seed = 3"""

CASES = {
    # an ideal torque: PD to a fixed target from the bandwidth, noise on the attitude and the rate
    "torque, pd, step, noise": (None, 'steering = "torque"\nbandwidth = 0.1\nnoise_attitude = 1e-4\n'
                                      'noise_rate = 1e-5\nseed = 11', ""),
    # PID (integral zero w_i K) along an eigenaxis slew, direct gains
    "torque, pid, slew, kp/kd": (None, 'steering = "torque"\nlaw = "pid"\nkp = [60.0, 50.0, 40.0]\n'
                                       'kd = [300.0, 250.0, 200.0]\nki = [2.0, 2.0, 1.0]\nslew_rate = 0.05\n'
                                       'slew_acceleration = 0.02', ""),
    # reaction wheels: minimum norm, the motor torque limit and the speed limit acting
    "rw, limits": ("rw", 'steering = "rw"\nbandwidth = 0.1\nwheel_torque_limit = 0.05\nwheel_speed_limit = 299.0',
                   # gimbals held at 0.6 rad: the spin axes out of the pyramid's base plane
                   "wheel_speed = [300.0, -303.0, 306.0, -309.0]\ngimbal_angle = [0.6, 0.6, 0.6, 0.6]"),
    "moore-penrose, slew": ("cmg", 'steering = "moore-penrose"\nbandwidth = 0.05\nslew_rate = 0.03\n'
                                   'slew_acceleration = 0.01', None),
    # the singularity-robust inverse with null motion (pinv and the delta gradient)
    "singularity-robust, null motion": ("cmg", 'steering = "singularity-robust"\nbandwidth = 0.05\n'
                                               'null_motion = 0.5\nsr_lambda = 0.02\nsr_mu = 5.0', None),
    # the dither, the gimbal rate limit and noise on every channel
    "wie-bailey-heiberg, rate limit, noise": ("cmg", 'steering = "wie-bailey-heiberg"\nbandwidth = 0.1\n'
                                                     'gimbal_rate_limit = 0.02\ndither_amplitude = 0.05\n' + NOISE,
                                              None),
    "vscmg, pid, slew, noise": ("vscmg", 'steering = "vscmg"\nlaw = "pid"\nintegral_frequency = 0.05\n'
                                         'bandwidth = 0.08\nslew_rate = 0.03\nslew_acceleration = 0.01\n'
                                         'vscmg_weight = 3.0\nvscmg_mu = 2.0\n' + NOISE, None),
}


@pytest.mark.parametrize("case", list(CASES))
def test_compiled_controller_runs_the_python_drivers_closed_loop(case):
    kind, text, initial = CASES[case]
    model = rigid(kind)
    if initial is None:
        initial = "wheel_speed = [300.0, 300.0, 300.0, 300.0]\ngimbal_angle = [0.1, -0.2, 0.3, 0.05]"
    if kind is None:
        initial = f"quaternion = [{', '.join(repr(x) for x in TARGET[:1] + [-x for x in TARGET[1:]])}]\n" + initial
    c, p = both(model, scenario(text, initial=initial))
    assert_same_run(c, p, model)
    # the run did what the case is about
    sat = c.info["control"]["saturated_samples"]
    if "limits" in case:
        assert sat["wheel_torque"] > 0 and sat["wheel_speed"] > 0, sat
    if "rate limit" in case:
        assert sat["gimbal_rate"] > 0, sat
    if "noise" in case:
        q = p.control.commanded_torque
        assert np.all(np.isfinite(q))


def test_compiled_vscmg_slew_of_the_flexible_bus_is_the_python_drivers(bus):
    """The flexible bus (4 modes relative to the clamped hub) with its VSCMGs
    along a slew: states, modes, record, report and checks to round-off."""
    sc = scenario('steering = "vscmg"\nbandwidth = 0.1\nslew_rate = 0.03\nslew_acceleration = 0.01\n'
                  'gimbal_rate_limit = 0.5', duration=6.0)
    c, p = both(bus, sc)
    assert_same_run(c, p, bus)
    assert c.info["control"]["peak_modal_amplitude"] > 0
    assert c.info["control"]["peak_surface_displacement"] is not None


def test_slices_ending_anywhere_change_nothing(monkeypatch, bus):
    """Python takes control back every slice (Ctrl-C, progress), inside a period
    or between two: with slices of ~50 evaluations after the first (2000; a
    period of the flexible bus takes about 130) the run is bit for bit the one
    of 0.05 s slices."""
    model = bus
    sc = scenario('steering = "vscmg"\nbandwidth = 0.1\n' + NOISE, duration=4.0)
    ref = fe2flex.simulate(model, sc)
    monkeypatch.setattr(compiled, "SLICE_SECONDS", 1e-9)
    seen = []
    short = fe2flex.simulate(model, sc, progress=lambda p: seen.append(p))
    slices = [p for p in seen if p.phase == "integrate"]
    assert len(slices) > 20
    inside = [p.time for p in slices if abs(p.time / 0.1 - round(p.time / 0.1)) > 1e-6]
    assert 0 < len(inside) < len(slices)            # slices end inside periods and between them
    assert [p.phase for p in seen[:2]] == ["compile", "compile"] and seen[-1].phase == "done"
    assert all(a.time <= b.time for a, b in zip(slices, slices[1:]))
    for name in ("quaternion", "omega", "gimbal_angle", "gimbal_rate", "wheel_speed", "gimbal_torque"):
        np.testing.assert_array_equal(getattr(short, name), getattr(ref, name), err_msg=name)
    np.testing.assert_array_equal(short.control.command, ref.control.command)
    assert short.n_rhs == ref.n_rhs


def test_ctrl_c_in_the_compiled_closed_loop_stops_the_run_where_it_is(monkeypatch, bus):
    """A KeyboardInterrupt between slices (where Python has control) is
    errors.Interrupted at the time the run had reached."""
    sc = scenario('steering = "vscmg"\nbandwidth = 0.1', duration=4.0)
    monkeypatch.setattr(compiled, "SLICE_SECONDS", 1e-9)
    calls = []

    def progress(p):
        if p.phase == "integrate":
            calls.append(p.time)
            if len(calls) == 20:
                raise KeyboardInterrupt

    with pytest.raises(Interrupted) as e:
        fe2flex.simulate(bus, sc, progress=progress)
    assert 0 < e.value.time < 4.0 and e.value.time == pytest.approx(calls[-1])


def test_a_singular_steering_system_is_the_same_error_in_both_drivers():
    """Two reaction wheels on one axis: D0 D0^T has rank 1 and a determinant of
    exactly 0, which neither driver can steer with."""
    w = pyramid_wheels().subset([0, 1])
    w = replace(w, spin_axis=np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]),
                gimbal_axis=np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), kind=("rw", "rw"))
    model = FlexModel.rigid(100.0, np.diag([50.0, 40.0, 30.0])).with_wheels(w)
    sc = scenario('steering = "rw"', initial="wheel_speed = [10.0, 10.0]")
    messages = []
    for loop in ("compiled", "python"):
        with pytest.raises(SimulationError) as e:
            fe2flex.simulate(model, sc, control_loop=loop)
        messages.append(str(e.value))
    assert messages[0] == messages[1] == "controller at t = 0 s: the steering law's 3x3 system is singular"


def test_control_loop_compiled_needs_the_builtin_controller_on_the_compiled_loop():
    model = rigid()
    sc = scenario('steering = "torque"', initial="")
    with pytest.raises(ParameterError, match="not a Python controller"):
        fe2flex.simulate(model, sc, controller=lambda t, m: {"torque": np.zeros(3)}, control_loop="compiled")
    with pytest.raises(ParameterError, match="not integrator 'RK45'"):
        fe2flex.simulate(model, sc, integrator="RK45", control_loop="compiled")
    with pytest.raises(ParameterError, match="'numba' is not one of compiled, python"):
        fe2flex.simulate(model, sc, control_loop="numba")
    # the numpy route runs the Python driver by itself
    assert fe2flex.simulate(model, sc, integrator="scipy-DOP853").info["control_loop"] == "python"


def test_pre_drawn_noise_is_the_stream_a_draw_per_sample_takes():
    """Sensor draws the whole run's noise at once; row by row it is what numpy's
    Generator gives drawing each sample's parts in turn (the seeded runs of
    before the compiled loop keep their numbers)."""
    from fe2flex.dynamics import StateLayout
    from fe2flex.simulation.closed_loop import Sensor
    from fe2flex.simulation.scenario import parse_scenario
    cfg = parse_scenario({"controller": {"noise_attitude": 1e-3, "noise_gimbal_angle": 2e-3,
                                         "noise_wheel_speed": 0.5, "seed": 5}}).controller
    sensor = Sensor(StateLayout(2, 3), cfg, 20)
    rng = np.random.default_rng(5)
    for row in sensor.noise:
        expect = np.concatenate([rng.normal(scale=1e-3, size=3), np.zeros(3), rng.normal(scale=2e-3, size=3),
                                 np.zeros(3), rng.normal(scale=0.5, size=3)])
        np.testing.assert_array_equal(row, expect)


# -- one sample of the compiled controller against the numpy controller ---------------
#: [controller] tables, one per law the compiled controller has (with the wheel kind it steers)
LAWS = {
    "torque, pd": (None, 'steering = "torque"\nbandwidth = 0.1'),
    "torque, pid, slew": (None, 'steering = "torque"\nlaw = "pid"\nkp = [60.0, 50.0, 40.0]\n'
                                'kd = [300.0, 250.0, 200.0]\nki = [2.0, 2.0, 1.0]\nslew_rate = 0.05\n'
                                'slew_acceleration = 0.02\nslew_start = 1.0'),
    "rw, weights none, limits": ("rw", 'steering = "rw"\nbandwidth = 0.1\nwheel_torque_limit = 0.05\n'
                                       'wheel_speed_limit = 250.0'),
    "moore-penrose": ("cmg", 'steering = "moore-penrose"\nbandwidth = 0.05\nslew_rate = 0.03\n'
                             'slew_acceleration = 0.01'),
    "singularity-robust, null motion": ("cmg", 'steering = "singularity-robust"\nbandwidth = 0.05\n'
                                               'null_motion = 0.5\nsr_lambda = 0.02\nsr_mu = 5.0'),
    "wie-bailey-heiberg, rate limit": ("cmg", 'steering = "wie-bailey-heiberg"\nbandwidth = 0.1\n'
                                              'gimbal_rate_limit = 0.02\ndither_amplitude = 0.05'),
    "vscmg, pid, slew": ("vscmg", 'steering = "vscmg"\nlaw = "pid"\nintegral_frequency = 0.05\nbandwidth = 0.08\n'
                                  'slew_rate = 0.03\nslew_acceleration = 0.01\nvscmg_weight = 3.0\nvscmg_mu = 2.0'),
}

unit = st.floats(-1.0, 1.0)


def states(K):
    """(q, omega rad/s, gamma rad, gammadot rad/s, Omega rad/s, noise on/off): a random state."""
    return st.tuples(st.lists(unit, min_size=4, max_size=4).filter(lambda q: np.dot(q, q) > 0.01),
                     st.lists(st.floats(-0.05, 0.05), min_size=3, max_size=3),
                     st.lists(st.floats(-np.pi, np.pi), min_size=K, max_size=K),
                     st.lists(st.floats(-0.1, 0.1), min_size=K, max_size=K),
                     st.lists(st.floats(150.0, 400.0), min_size=K, max_size=K),
                     st.booleans())


@pytest.mark.parametrize("law", list(LAWS))
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_one_compiled_control_sample_is_the_numpy_controllers_on_random_states(law, data):
    """kernels.control_sample against AttitudeController + Sensor + command_vector +
    _record (the Python driver's sample) on random states, two samples in a row
    (the PID integral and the nominal momentum carried): the held input vector and
    the record to round-off, relative to the condition of the law's 3x3 system."""
    from fe2flex.control import kernels as kc
    from fe2flex.control.controller import AttitudeController
    from fe2flex.control.steering import torque_jacobians
    from fe2flex.dynamics import StateLayout
    from fe2flex.simulation.closed_loop import ControlLog, Sensor, _record, command_vector, controller_config
    kind, text = LAWS[law]
    model = rigid(kind)
    K, N = model.n_wheels, model.n_modes
    seed = data.draw(st.integers(0, 99))
    sc = scenario(text + "\n" + NOISE.replace("seed = 3", f"seed = {seed}"), initial="").fitted(model)
    cfg = controller_config(sc)
    q0 = np.asarray(TARGET[:1] + [-x for x in TARGET[1:]])
    ref, sensor = AttitudeController(model, cfg, q0), Sensor(StateLayout(N, K), cfg, 2)
    ctl = AttitudeController(model, cfg, q0)
    cm, cs = kc.pack_controller(ctl, N, sensor.attitude), kc.controller_state(ctl)
    lay = StateLayout(N, K)
    t = data.draw(st.floats(0.0, 30.0))
    for k in range(2):
        q, w, g, gd, Om, noisy = data.draw(states(K))
        if not noisy:
            sensor.noise[k] = 0.0
        y = lay.pack(quaternion=np.asarray(q) / np.linalg.norm(q), omega=np.asarray(w), gimbal_angle=np.asarray(g),
                     gimbal_rate=np.asarray(gd), wheel_speed=np.asarray(Om))
        m = sensor(k, t, y)
        cond = 1.0
        if K:
            D0, D = torque_jacobians(model.wheels, m.gimbal_angle, m.wheel_speed, m.omega)
            Q = {"rw": D0, "cmg": D, "vscmg": np.hstack([D0, D])}[kind]
            cond = np.linalg.cond(Q @ Q.T)
            assume(cond < 1e8)
        cmd = ref(t, m)
        log = ControlLog(time=np.zeros(1), commanded_torque=np.full((1, 3), np.nan),
                         delivered_torque=np.full((1, 3), np.nan), reference=np.full((1, 4), np.nan),
                         pointing_error=np.full(1, np.nan), singularity=np.full(1, np.nan),
                         saturated=np.zeros((1, 3), dtype=np.int8), command=np.zeros((1, 2 * K + 6 + N)))
        _record(log, 0, cmd, command_vector(cmd, ref.drive, K, N), y, lay, cfg["target"])
        u, rec = np.empty(2 * K + 6 + N), np.empty(kc.REC_SIZE)
        assert kc.control_sample(t, y, sensor.noise[k], cm, cs, u, rec) == kc.OK
        # round-off through the solve, and the delta gradient's central difference (step 1e-6) for null motion
        tol = 1e-13 * cond + (1e-8 if "null" in law else 1e-13)
        for name, got, want in (("command", u, log.command[0]),
                                ("commanded", rec[kc.REC_COMMANDED:kc.REC_COMMANDED + 3], log.commanded_torque[0]),
                                ("delivered", rec[kc.REC_DELIVERED:kc.REC_DELIVERED + 3], log.delivered_torque[0]),
                                ("reference", rec[kc.REC_REFERENCE:kc.REC_REFERENCE + 4], log.reference[0]),
                                ("pointing error", rec[kc.REC_ERROR:kc.REC_ERROR + 1], log.pointing_error)):
            np.testing.assert_allclose(got, want, rtol=0, atol=tol * max(np.max(np.abs(want)), 1.0), err_msg=name)
        if K:
            assert rec[kc.REC_SINGULARITY] == pytest.approx(log.singularity[0], rel=1e-12, abs=1e-14)
        else:
            assert np.isnan(rec[kc.REC_SINGULARITY]) and np.isnan(log.singularity[0])
        np.testing.assert_array_equal(rec[kc.REC_SATURATED:] != 0, log.saturated[0] != 0)
        np.testing.assert_allclose(cs[kc.CS_INTEGRAL:kc.CS_INTEGRAL + 3], ref.law.integral, rtol=1e-13, atol=1e-16)
        t += float(cfg["period"])
