"""The stiff-mode integrator (fe2flex.simulation.stiff, docs/theory.md §9): DOP853
with the linear modal part advanced exactly. Its flow is the exponential of the
part it takes out, it is DOP853 itself when there is no modal part, it agrees
with DOP853 at tight tolerance on the plate (free and hub-clamped) and on the
four-VSCMG sample, driven and damped, and the drifts a run reports are the ones
its states have."""
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from fe2flex import extract
from fe2flex.dynamics import numba_available
from fe2flex.simulation.run import make_dynamics, simulate
from fe2flex.simulation.scenario import scenario_from_text

from test_compiled_integrator import STATES, assert_same_run
from test_simulation_conservation import DRIVEN, FREE, drifts, vscmg_model

pytestmark = pytest.mark.skipif(not numba_available(), reason="numba not installed")

SAMPLES = Path(__file__).resolve().parent.parent / "sample_meshes" / "calculix"
_models: dict = {}


def plate(job="plate_free", zeta=0.0):
    if job not in _models:
        _models[job] = extract(SAMPLES / f"{job}.frd")[0]
    m = _models[job]
    if zeta:
        w = 2 * np.pi * m.frequency
        from dataclasses import replace
        m = replace(m, modal_damping=np.diag(2 * zeta * w * np.diag(m.modal_mass)))
    return m


#: the plate spinning and tumbling with all 8 modes moving (mass-normalised: eps in
#: kg^1/2 m, so 1e-4 is ~0.1 mm at the corners)
PLATE = """
[simulation]
duration = {duration}
output_step = 0.002
rtol = {rtol}
atol = 1e-13
[initial]
omega = [0.3, -0.2, 1.0]
velocity = [0.01, 0.02, 0.0]
eps = [1e-4, -2e-4, 1e-4, 0.5e-4, 1e-4, -1e-4, 0.3e-4, 1e-4]
eps_dot = [0.0, 0.01, 0.0, -0.01, 0.02, 0.0, 0.0, 0.01]
"""

#: modal forces on the lowest and the top mode, a ramp and a step (internal to the
#: body: P and H stay constant, E - E0 balances their work and the damping's, §6)
DRIVE = """
[[input]]
load = "modal"
mode = 0
profile = "ramp"
start = 0.0
end = 0.04
after = 0.5
[[input]]
load = "modal"
mode = 7
profile = "step"
time = 0.03
after = 0.2
"""


def assert_same_states(a, b, tol):
    """assert_same_run (tests/test_compiled_integrator.py) over the states a run has."""
    for name in STATES:
        x, y = getattr(a, name), getattr(b, name)
        if y.size:
            np.testing.assert_allclose(x, y, rtol=0, atol=3 * tol * max(1.0, np.max(np.abs(y))), err_msg=name)


def plate_run(integrator, rtol, duration=0.06, job="plate_free", zeta=0.0, drive=""):
    model = plate(job, zeta)
    sc = scenario_from_text(PLATE.format(duration=duration, rtol=rtol) + drive)
    return model, simulate(model, sc, integrator=integrator)


# -- the flow -------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 1e7), st.floats(0.0, 5e3), st.floats(0.0, 0.05))
def test_oscillator_flow_is_the_exponential_of_its_2x2_matrix_both_ways(w2, a, tau):
    # under-, critically and over-damped: exp(±tau [[0, 1], [-w2, -2a]])
    from fe2flex.simulation.stiff_flow import oscillator_pair
    plus, minus = np.empty(4), np.empty(4)
    oscillator_pair(w2, a, tau, plus, minus)
    A = np.array([[0.0, 1.0], [-w2, -2.0 * a]])
    for got, sign in ((plus, 1.0), (minus, -1.0)):
        want = expm(sign * tau * A)
        np.testing.assert_allclose(got.reshape(2, 2), want, rtol=0, atol=1e-9 * np.abs(want).max())


def _coefficients(lin, tau):
    from fe2flex.simulation.stiff_flow import oscillator_pair
    coef, back = np.empty((lin.n, 4)), np.empty((lin.n, 4))
    for j in range(lin.n):
        oscillator_pair(lin.w2[j], lin.a[j], tau, coef[j], back[j])
    return coef, back


def _linear_part(model, text):
    from fe2flex.simulation.compiled import CompiledRun
    from fe2flex.simulation.inputs import encode_inputs
    from fe2flex.simulation.run import initial_state
    from fe2flex.simulation.stiff_flow import linear_part
    sc = scenario_from_text(text).fitted(model)
    dyn = make_dynamics(model, sc)
    run = CompiledRun(dyn, encode_inputs(sc, model), initial_state(dyn, sc), 0.0, rtol=1e-9, atol=1e-12)
    return run, linear_part(run, run.y, 0.0)[0]


@pytest.mark.parametrize("job", ["plate_free", "plate_hub_clamped"])
def test_the_flow_is_generated_by_the_part_the_remainder_takes_out(job):
    # d/dtau exp(tau L) y at 0 is L y, the very thing subtract_linear removes from f:
    # the scheme's two halves describe one L (else it would not be consistent)
    from fe2flex.simulation.stiff_flow import flow, flow_work, subtract_linear
    run, lin = _linear_part(plate(job, zeta=0.01), PLATE.format(duration=1.0, rtol=1e-9))
    assert lin.n == 8
    rng = np.random.default_rng(1)
    y = run.y
    y[lin.eps:lin.eps + 8] = 1e-4 * rng.standard_normal(8)
    y[lin.epsdot:lin.epsdot + 8] = 1e-1 * rng.standard_normal(8)
    fw = flow_work(lin)
    h = 1e-7
    ahead, behind = (np.empty_like(y) for _ in range(2))
    coef, back = _coefficients(lin, h)
    flow(lin, coef, y, ahead, fw)
    flow(lin, back, y, behind, fw)
    rate = (ahead - behind) / (2 * h)           # central difference: O(h^2 |L|^3 y)
    Ly = np.zeros_like(y)
    subtract_linear(lin, y, Ly, fw)
    np.testing.assert_allclose(rate, -Ly, rtol=0, atol=1e-6 * np.abs(Ly).max())
    # the flow composes, exp(2 tau L) = exp(tau L) exp(tau L), and inverts
    once = np.empty_like(y)
    coef, back = _coefficients(lin, 1e-3)
    flow(lin, coef, y, once, fw)
    flow(lin, coef, once, once, fw)
    twice = np.empty_like(y)
    flow(lin, _coefficients(lin, 2e-3)[0], y, twice, fw)
    np.testing.assert_allclose(once, twice, rtol=0, atol=1e-12 * np.abs(y).max())
    flow(lin, back, twice, twice, fw)
    flow(lin, back, twice, twice, fw)
    np.testing.assert_allclose(twice, y, rtol=0, atol=1e-12 * np.abs(y).max())


def test_linear_part_has_the_coupled_frequencies_of_the_hub_clamped_plate():
    # docs/theory.md §9: the oscillators' frequencies solve k phi = w^2 M_eff phi with
    # M_eff the modal mass less what the free platform takes (§2.7, §4.1): above the
    # clamped ones (M_eff <= m), equal to them for the free plate (L = S = 0)
    # (at rest and undeformed: away from it M_eff has the O(eps) terms of §3.2)
    rest = "[simulation]\nduration = 1.0\n"
    free = plate("plate_free")
    _, lin = _linear_part(free, rest)
    np.testing.assert_allclose(np.sqrt(lin.w2) / (2 * np.pi), free.frequency, rtol=1e-6)
    hub = plate("plate_hub_clamped")
    _, lin = _linear_part(hub, rest)
    m, k, L, S = hub.modal_mass, hub.modal_stiffness, hub.L, hub.S
    J, M, c0 = hub.inertia, hub.mass, hub.first_moment
    from fe2flex.model import skew
    R = np.block([[M * np.eye(3), -skew(c0)], [skew(c0), J]])
    LS = np.vstack([L.T, S.T])                          # (6, N)
    Meff = m - LS.T @ np.linalg.solve(R, LS)
    from scipy.linalg import eigh
    want = np.sqrt(eigh(k, Meff, eigvals_only=True))
    np.testing.assert_allclose(np.sqrt(lin.w2), want, rtol=1e-9)
    assert np.all(np.sqrt(lin.w2) / (2 * np.pi) > hub.frequency * (1 + 1e-3))


# -- whole runs -------------------------------------------------------------------
def test_stiff_without_modes_is_dop853_step_for_step():
    # the rigid hypothesis has no modal part (L = 0): the scheme is DOP853's own
    model = vscmg_model(zeta=0.02)
    sc = scenario_from_text(DRIVEN.format(duration=6.0, formulation="explicit"))
    a = simulate(model, sc, integrator="stiff", hypotheses="rigid")
    b = simulate(model, sc, integrator="DOP853", hypotheses="rigid")
    assert (a.n_rhs, a.info["accepted_steps"], a.info["rejected_steps"]) == \
        (b.n_rhs, b.info["accepted_steps"], b.info["rejected_steps"])
    for name in STATES:
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-13, atol=1e-13, err_msg=name)


@pytest.mark.parametrize("job", ["plate_free", "plate_hub_clamped"])
def test_stiff_agrees_with_dop853_on_the_plate_at_tight_tolerance(job):
    _, a = plate_run("stiff", 1e-12, job=job)
    _, b = plate_run("DOP853", 1e-12, job=job)
    # both to within their global error: DOP853 over ~50 periods of the 781 Hz mode at
    # rtol 1e-12 (a few 1e-10 of the modal scale; the stiff one turns the modes exactly)
    assert_same_states(a, b, 1e-9)
    assert a.n_rhs < b.n_rhs / 2


def test_stiff_agrees_with_dop853_on_the_driven_damped_vscmg_sample():
    # four VSCMGs (torque- and acceleration-driven axes, every profile kind), damped
    # modes with L, S and P non-zero: the linear part couples to the platform and wheels
    model = vscmg_model(zeta=0.02)
    sc = scenario_from_text(DRIVEN.format(duration=8.0, formulation="explicit").replace(
        "rtol = 1e-12", "rtol = 1e-11"))
    a = simulate(model, sc, integrator="stiff")
    b = simulate(model, sc, integrator="DOP853")
    assert_same_run(a, b, 1e-9)
    d = drifts(a, model)
    assert d["angular_momentum"] < 1e-9 and d["linear_momentum"] < 1e-9 and d["energy"] < 1e-9, d


@pytest.mark.parametrize("zeta", [0.5, 2.0])
def test_stiff_agrees_with_dop853_on_heavily_damped_and_overdamped_modes(zeta):
    # free modes decaying from rest for 1000 s: the steps grow far past the modes'
    # decay time. Each stage slope is exp(−c h L) of the remainder, which grows as
    # e^(a c h) there and comes back in the platform's rows only by cancellation:
    # without lawson.step_limit, at damping 0.5, |omega| went from 1e-8 to 1e30 rad/s
    # (with eps[0] alone) or the modal rates ended 1.27 away from DOP853's (these),
    # and at 2.0 the run stopped at the |omega| limit at t = 592 s
    sc = scenario_from_text("[simulation]\nduration = 1000\noutput_step = 50\nrtol = 1e-6\n"
                            "[initial]\neps = [0.01, -0.02, 0.005, 0.01]\n")
    model = vscmg_model(zeta=zeta)
    a = simulate(model, sc, integrator="stiff")
    b = simulate(model, sc, integrator="DOP853")
    assert_same_states(a, b, 1e-6)                  # both to about their tolerance


def _errors_from_states(model, traj):
    """max |E − E0 − W|, max |P − P0|, max |H − H0| over the run from the numpy
    reference (core.Dynamics.energy and .momentum, the full mass matrix) of the
    returned states: not the run's own (compiled) diagnostics."""
    sc = scenario_from_text(PLATE.format(duration=1.0, rtol=1e-9)).fitted(model)
    dyn = make_dynamics(model, sc)
    lay = dyn.layout
    E, P, H = [], [], []
    for n in range(len(traj.time)):
        y = lay.pack(position=traj.position[n], velocity=traj.velocity[n], quaternion=traj.quaternion[n],
                     omega=traj.omega[n], eps=traj.eps[n], eps_dot=traj.eps_dot[n], work=traj.work[n:n + 1])
        E.append(sum(dyn.energy(y)))
        p, h = dyn.momentum(y)
        P.append(p)
        H.append(h)
    E, P, H = np.array(E), np.array(P), np.array(H)
    return {"energy": np.max(np.abs(E - E[0] - traj.work)),
            "linear_momentum": np.max(np.linalg.norm(P - P[0], axis=1)),
            "angular_momentum": np.max(np.linalg.norm(H - H[0], axis=1))}


@pytest.mark.parametrize("zeta, drive", [(0.0, ""), (0.02, DRIVE)], ids=["free", "driven-damped"])
def test_stiff_run_reports_the_drifts_its_states_have(zeta, drive):
    from fe2flex.simulation.diagnostics import conservation_checks
    model, traj = plate_run("stiff", 1e-9, zeta=zeta, drive=drive)
    checks = {c.name: c for c in conservation_checks(traj, model, 1.0, 1.0)}
    independent = _errors_from_states(model, traj)
    for name, err in independent.items():
        # the reported absolute error is the one the states have (the compiled
        # diagnostics equal the numpy ones to 1e-12 of the scale: docs/theory.md §8.4)
        assert abs(checks[name].absolute - err) <= 1e-3 * err + 1e-11 * checks[name].scale, (name, checks[name], err)
    d = {k: c.drift for k, c in checks.items()}
    # and what it reaches at rtol 1e-9 (docs/theory.md §9.4: the drift follows rtol)
    assert d["energy"] < 1e-8 and d["angular_momentum"] < 1e-8, d
    if zeta:     # the balance is not trivial: the loads and the damping did work
        assert np.max(np.abs(traj.work)) > 1e-3 * np.max(traj.energy)


def test_stiff_runs_the_closed_loop_as_dop853_does():
    # the controller's command held over each 0.1 s sample, the integrator restarted
    # (and the linear part retaken) at every one: the hub-clamped bus, four VSCMGs
    import fe2flex
    from fe2flex.cli.demo import pyramid_wheels
    from test_closed_loop import SAMPLES as ROOT, SLEW, rotation, toml_list
    model = extract(ROOT / "calculix" / "bus_hub_clamped.frd", damping_ratio=0.005)[0]
    model = model.select_modes(range(4)).with_wheels(pyramid_wheels())
    runs = {}
    for integrator in ("stiff", "DOP853"):
        sc = scenario_from_text(SLEW.format(integrator=integrator, steering="vscmg",
                                            target=toml_list(rotation([0, 0.6, 0.8], np.radians(10))))
                                .replace("duration = 20.0", "duration = 4.0"))
        runs[integrator] = fe2flex.simulate(model, sc)
    a, b = runs["stiff"], runs["DOP853"]
    assert a.info["integrator"] == "stiff" and len(a.control.time) == 40
    assert_same_states(a, b, 1e-8)
    d = drifts(a, model)
    assert d["angular_momentum"] < 1e-8 and d["energy"] < 1e-8, d


def test_dop853_is_stable_on_the_imaginary_axis_up_to_h_omega_5_96():
    # docs/theory.md §9.1: the bound DOP853 puts on the step of an undamped mode,
    # from the stability function R(z) = 1 + z b^T (1 - z A)^-1 1 of its tableau
    from fe2flex.simulation.dop853 import A, B, N_STAGES
    from fe2flex.simulation.stiff_choice import DOP853_IMAGINARY_LIMIT
    a = A[:N_STAGES, :N_STAGES]

    def R(z):
        return 1 + z * B @ np.linalg.solve(np.eye(N_STAGES) - z * a, np.ones(N_STAGES))

    y = np.linspace(0.01, DOP853_IMAGINARY_LIMIT, 400)
    assert max(abs(R(1j * v)) for v in y) <= 1 + 1e-12
    assert abs(R(1j * (DOP853_IMAGINARY_LIMIT + 0.01))) > 1


def test_auto_takes_stiff_where_the_top_mode_bounds_dop853_and_says_why():
    # docs/theory.md §9.5: the plate's 781 Hz mode bounds DOP853 to 5.96 / 4910 =
    # 1.2 ms while a 1 rad/s tumble over 1 s at rtol 1e-9 needs 0.075 / 6.28 = 12 ms
    from fe2flex.simulation.run import choose_integrator
    from fe2flex.simulation.stiff_choice import choose, coupled_top_frequency
    model = plate()
    sc = scenario_from_text(PLATE.format(duration=1.0, rtol=1e-9)).fitted(model)
    dyn = make_dynamics(model, sc)
    np.testing.assert_allclose(coupled_top_frequency(dyn), 2 * np.pi * model.frequency[-1], rtol=1e-6)
    name, why = choose(dyn, sc)
    assert name == "stiff" and why.startswith("auto: stiff") and "781.4 Hz" in why
    assert choose_integrator(dyn, "auto", sc).scheme == "stiff"
    # restarts every 1 ms (a 1 kHz sample period): DOP853's bound is then no limit
    assert choose(dyn, sc, shortest_segment=1e-3)[0] == "DOP853"
    # a driven run takes DOP853: the forced modal response is not what the scheme makes exact (§9.3)
    driven = scenario_from_text(PLATE.format(duration=1.0, rtol=1e-9) + DRIVE).fitted(model)
    name, why = choose(dyn, driven)
    assert name == "DOP853" and "driven" in why
    # the four-VSCMG sample's modes (0.1..0.8 Hz) never bound DOP853: the run says so
    slow = vscmg_model(zeta=0.02)
    sc = scenario_from_text(DRIVEN.format(duration=2.0, formulation="explicit"))
    traj = simulate(slow, sc, integrator="auto")
    assert traj.info["messages"][0].startswith("auto: DOP853") and traj.info["integrator"] == "DOP853"
    # the report carries the choice as a note of the run, not as a warning
    from fe2flex.simulation.report import format_report, run_report
    report = run_report(slow, sc, traj)
    assert report["run"]["integrator_notes"] == [traj.info["messages"][0]]
    assert not any("auto:" in w for w in report["warnings"])
    assert "integrator: auto: DOP853" in format_report(report)


def test_the_free_plate_tumbling_about_its_mass_centre_passes_its_momentum_checks_with_either_integrator():
    # P = 0 there: its scale was the round-off of c0 and L (4e-13 N s) and the stiff
    # run's 4e-15 N s of round-off failed the check; what the parts carry as the
    # plate turns is sqrt(M tr(J) / 2) |omega| (fe2flex/simulation/diagnostics.py)
    from fe2flex.simulation.diagnostics import conservation_checks, momentum_scales
    model = plate("plate_free")
    text = PLATE.replace("velocity = [0.01, 0.02, 0.0]\n", "").replace("eps = [1e-4, -2e-4", "eps = [1e-6, -2e-6")
    for integrator in ("stiff", "DOP853"):
        traj = simulate(model, scenario_from_text(text.format(duration=0.06, rtol=1e-6)), integrator=integrator)
        P_scale, _ = momentum_scales(traj, model)
        assert P_scale >= np.sqrt(model.mass * np.trace(model.inertia) / 2) * np.max(np.linalg.norm(traj.omega, axis=1))
        checks = {c.name: c for c in conservation_checks(traj, model, 1e-6, 1e-6)}
        assert checks["linear_momentum"].passed and checks["angular_momentum"].passed, (integrator, checks)
