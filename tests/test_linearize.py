"""The linearisation (fe2flex.control.linearize) against the non-linear equations
it comes from and against what a control engineer knows of flexible spacecraft:
free-free poles, clamped-frequency zeros, nutation and spin stability, and the
linear response as the first-order term of the non-linear one."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import eig, eigh, expm

from fe2flex.control import OperatingPoint, linearize
from fe2flex.control.statespace import pole_resolution
from fe2flex.dynamics import Dynamics, Loads, StateLayout, WheelDrive
from fe2flex.extraction import extract
from fe2flex.model import FlexModel, WheelCluster, skew
from fe2flex.simulation.run import simulate
from fe2flex.simulation.scenario import scenario_from_text

from dynamics_fixtures import random_model, random_state

SAMPLES = Path(__file__).parents[1] / "sample_meshes"


@pytest.fixture(scope="module")
def bus():
    """The CalculiX bus with its hub clamped (docs/theory.md §2.8: the rigid platform with
    flexible appendages), undamped so the poles sit on the imaginary axis."""
    model, _ = extract(SAMPLES / "calculix" / "bus_hub_clamped.frd", damping_ratio=0.0)
    return model


def linear_rate_of_rhs(model, point, co, x, du):
    """dx/dt of the linear state x under input deviation du from Dynamics.rhs
    through the exact chart (coordinates.py)."""
    y = co.to_nonlinear(x)
    gv, sv, f, g, Q = co.inputs(du)
    drive = WheelDrive(point.gimbal_mode, point.spin_mode, lambda t, yy: (gv, sv)) if model.n_wheels else None
    dyn = Dynamics(model, drive=drive, loads=Loads(lambda t, yy: (f, g, Q)), hypotheses=point.hypotheses,
                   backend="numpy")
    return co.linear_rate(y, dyn.rhs(0.0, y))


def central_differences(fun, n, h):
    return np.column_stack([(fun(h * e) - fun(-h * e)) / (2 * h) for e in np.eye(n)])


def assert_matches_differences(J, Jfd, rtol=1e-7):
    """Entry by entry to rtol of the matrix's largest entry in its row block
    (the rows' units differ), reporting the worst entry."""
    scale = np.maximum(np.abs(J).max(axis=1, keepdims=True), 1e-300)
    err = np.abs(J - Jfd) / scale
    i, k = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() <= rtol, (i, k, J[i, k], Jfd[i, k], err.max())


# -- the Jacobian against the non-linear right-hand side ---------------------------
@pytest.mark.parametrize("seed, hypotheses, translation, gimbal_accel", [
    (0, "full", False, False), (1, "full", True, True), (2, "no-translation", False, True),
    (3, "rigid", True, False)])
def test_jacobian_equals_central_differences_of_the_nonlinear_rhs(seed, hypotheses, translation, gimbal_accel):
    """At a random state far from any equilibrium (every rate, deformation and
    wheel speed non-zero, a non-diagonal modal mass, one wheel of each kind,
    inputs on every axis), A and B agree with central differences of
    Dynamics.rhs taken through the exact chart to 1e-7."""
    rng = np.random.default_rng(seed)
    model = random_model(rng, 4, 3, kinds=("vscmg", "cmg", "rw"))
    y = random_state(rng, StateLayout(4, 3))
    point = OperatingPoint.at_state(model, hypotheses=hypotheses).with_state(y).with_inputs(
        gimbal_value=rng.normal(size=3), spin_value=rng.normal(size=3), force=rng.normal(size=3),
        torque=rng.normal(size=3), modal_force=rng.normal(size=4))
    if gimbal_accel:   # the VSCMG's gimbal driven by a prescribed acceleration
        point = replace(point, gimbal_mode=("acceleration",) + point.gimbal_mode[1:])
    sys = linearize(model, point, translation=translation)
    co = sys.coordinates
    zx, zu = np.zeros(co.nx), np.zeros(co.nu)
    F = lambda x, du: linear_rate_of_rhs(model, point, co, x, du)  # noqa: E731
    np.testing.assert_allclose(F(zx, zu), sys.x_dot0, rtol=1e-12, atol=1e-12)
    assert not sys.is_equilibrium
    assert_matches_differences(sys.A, central_differences(lambda dx: F(dx, zu), co.nx, 1e-6))
    assert_matches_differences(sys.B, central_differences(lambda du: F(zx, du), co.nu, 1e-4))


def test_rest_with_stored_wheel_momentum_is_an_equilibrium(bus):
    """With omega = 0 every gyroscopic and centrifugal term vanishes whatever the
    wheels store (docs/theory.md §3.4): x_dot0 = 0."""
    from fe2flex.cli.demo import pyramid_wheels
    model = bus.with_wheels(pyramid_wheels())
    sys = linearize(model, OperatingPoint.at_state(model, wheel_speed=[300.0, -200.0, 100.0, 250.0],
                                                   gimbal_angle=[0.1, 0.2, 0.3, 0.4]))
    assert sys.is_equilibrium, sys.equilibrium_message()
    assert np.all(sys.x_dot0 == 0.0)


# -- poles and zeros of the flexible spacecraft -------------------------------------------
def free_free_frequencies(model, rigid_block: str) -> np.ndarray:
    """omega (rad/s) of k against the Schur complement m - [L S] M_rb^-1 [L S]^T:
    the unconstrained structure's frequencies. rigid_block "6": translation and
    rotation free; "3": rotation only (O held)."""
    M, c, J = model.mass, model.first_moment, model.inertia
    if rigid_block == "6":
        Mrb = np.block([[M * np.eye(3), -skew(c)], [skew(c), J]])
        LS = np.hstack([model.L, model.S])
    else:
        Mrb, LS = J, model.S
    m_ff = model.modal_mass - LS @ np.linalg.solve(Mrb, LS.T)
    return np.sqrt(eigh(model.modal_stiffness, m_ff, eigvals_only=True))


def imaginary_frequencies(lam, tol):
    return np.sort(lam.imag[(lam.imag > tol) & (np.abs(lam.real) <= tol)])


@pytest.mark.parametrize("hypotheses, block", [("full", "6"), ("no-translation", "3")])
def test_flexible_poles_at_rest_are_the_free_free_frequencies(bus, hypotheses, block):
    sys = linearize(bus, OperatingPoint.at_state(bus, hypotheses=hypotheses))
    lam = sys.poles()
    tol = pole_resolution(sys.A)
    w = imaginary_frequencies(lam, tol)
    expected = free_free_frequencies(bus, block)
    np.testing.assert_allclose(w, expected, rtol=1e-9)
    # the rest are the rigid-body zeros (theta' = omega: Jordan blocks)
    assert np.sum(np.abs(lam) <= tol) == 6
    # free-free frequencies lie above the clamped ones (Rayleigh; 1e-7: the
    # .frd frequencies against k and m)
    assert np.all(expected >= 2 * np.pi * np.sort(bus.frequency) * (1 - 1e-7))


def transmission_zeros(A, B, C):
    """Finite generalized eigenvalues of the Rosenbrock pencil [[A, B], [C, 0]]."""
    nx, nu = B.shape
    P = np.block([[A, B], [C, np.zeros((C.shape[0], nu))]])
    E = np.zeros_like(P)
    E[:nx, :nx] = np.eye(nx)
    z = eig(P, E, right=False)
    return z[np.isfinite(z)]


def test_collocated_force_torque_to_velocity_rate_zeros_are_the_clamped_frequencies(bus):
    """Holding the platform still (v = omega = 0) leaves m epsddot + k eps = 0:
    the zeros of the 6x6 collocated (f, g) -> (v, omega) system are +-i 2 pi f_i,
    the model's own (hub-clamped) frequencies: exactly those of k against m, and
    ccx's (printed to 7 digits in the .frd) to 2e-6."""
    sys = linearize(bus, translation=True)
    rows = [sys.index("state", n) for n in ("velocity_x", "velocity_y", "velocity_z",
                                            "omega_x", "omega_y", "omega_z")]
    cols = [sys.index("input", n) for n in ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")]
    C = np.eye(sys.nx)[rows]
    z = transmission_zeros(sys.A, sys.B[:, cols], C)
    w = imaginary_frequencies(z, 1e-6)
    np.testing.assert_allclose(w, np.sqrt(eigh(bus.modal_stiffness, bus.modal_mass, eigvals_only=True)), rtol=1e-9)
    np.testing.assert_allclose(w, np.sort(2 * np.pi * bus.frequency), rtol=2e-6)


@pytest.mark.parametrize("axis", "xyz")
def test_collocated_torque_to_rate_zeros_interlace_the_poles(bus, axis):
    """A collocated undamped SISO pair on a free body (torque g_x to rate omega_x)
    alternates zeros and poles up the imaginary axis, a zero first: holding
    omega_x = 0 is a constraint, and each constrained frequency lies below the
    free one of the same rank (Rayleigh): z_1 <= p_1 <= z_2 <= p_2 <= ... (modes
    that do not couple to the axis appear as both, a cancelling pair)."""
    sys = linearize(bus)
    i, k = sys.index("state", f"omega_{axis}"), sys.index("input", f"torque_{axis}")
    tol = pole_resolution(sys.A)
    p = imaginary_frequencies(sys.poles(), tol)
    z = imaginary_frequencies(transmission_zeros(sys.A, sys.B[:, [k]], np.eye(sys.nx)[[i]]), 1e-6)
    assert p.size == z.size == bus.n_modes
    slack = 1e-9 * p.max()
    assert np.all(z <= p + slack), (z, p)
    assert np.all(p[:-1] <= z[1:] + slack), (z, p)
    assert np.any(p - z > 1e-3 * p), "the axis couples to no mode: nothing was tested"


def spinning_body(Ix, Iy, Iz, wheel_axis=2):
    """A rigid body (principal inertia Ix, Iy, Iz about O at its centre of mass)
    with one reaction wheel at O spinning about a principal axis."""
    e = np.eye(3)
    g, s = e[(wheel_axis + 1) % 3], e[wheel_axis]
    w = WheelCluster(np.zeros((1, 3)), g[None], s[None], np.array([2.0]), np.array([0.02]),
                     np.array([0.05]), np.array([0.03]), np.array([0.04]), ("rw",))
    return FlexModel.rigid(50.0, np.diag([Ix, Iy, Iz])).with_wheels(w)


@pytest.mark.parametrize("omega0, Omega", [(0.0, 500.0), (0.3, 0.0), (0.3, 200.0), (-0.2, 150.0)])
def test_spin_about_a_principal_axis_has_the_closed_form_transverse_poles(omega0, Omega):
    """Euler's equations with a free wheel (absolute wheel rate constant) about
    omega = omega0 z: lambda^2 = -((Iz - Iy) omega0 + h)((Iz - Ix) omega0 + h) / (Ix Iy),
    h = Iws Omega, I the inertias with the assembly's; omega0 = 0 is the nutation
    pole h / sqrt(Ix Iy), Omega = 0 the major/minor axis rule (here unstable: Iz
    between Ix and Iy)."""
    model = spinning_body(30.0, 10.0, 20.0)
    w = model.wheels
    JT = model.inertia + w.assembly_inertia(np.zeros(1))
    Ix, Iy, Iz = np.diag(JT)
    h = w.Iws[0] * Omega
    lam2 = -((Iz - Iy) * omega0 + h) * ((Iz - Ix) * omega0 + h) / (Ix * Iy)
    point = OperatingPoint.at_state(model, omega=[0.0, 0.0, omega0], wheel_speed=[Omega])
    sys = linearize(model, point)
    assert sys.is_equilibrium
    rows = [sys.index("state", n) for n in ("omega_x", "omega_y")]
    lam = np.linalg.eigvals(sys.A[np.ix_(rows, rows)])
    np.testing.assert_allclose(np.sort_complex(lam ** 2), [lam2, lam2], rtol=1e-12, atol=1e-14)
    # the same poles are in the whole model, whatever the body axes (rotated frame)
    R = expm(skew(np.array([0.3, -0.5, 0.8])))
    rotated = model.rotated(R)
    sys_r = linearize(rotated, OperatingPoint.at_state(rotated, omega=R @ [0.0, 0.0, omega0], wheel_speed=[Omega]))
    lam_r = sys_r.poles()
    for target in np.sqrt(complex(lam2)) * np.array([1, -1]):
        assert np.min(np.abs(lam_r - target)) <= 1e-9 * max(1.0, abs(target))


# -- the linear response is the first-order part of the non-linear one -----------------
RUN = """
[simulation]
duration = 3.0
output_step = 0.05
rtol = 1e-11
atol = 1e-14
[initial]
quaternion = {quaternion}
omega = {omega}
eps = {eps}
eps_dot = {eps_dot}
gimbal_angle = {gimbal_angle}
gimbal_rate = {gimbal_rate}
wheel_speed = {wheel_speed}
{inputs}
"""


def _run_from_linear(model, co, x0, du):
    y0 = StateLayout(model.n_modes, model.n_wheels).unpack(co.to_nonlinear(x0))
    gv, sv, f, g, Q = co.inputs(du)
    inputs = []
    for j in range(model.n_wheels):
        for axis, v in (("gimbal", gv[j]), ("spin", sv[j])):
            inputs.append(f'[[input]]\nwheel = {j}\naxis = "{axis}"\nkind = "torque"\nvalue = {float(v)!r}\n')
    inputs.append(f'[[input]]\nload = "torque"\ndirection = {[float(v) for v in g]}\nvalue = 1.0\n')
    text = RUN.format(inputs="\n".join(inputs), **{k: list(map(float, v)) for k, v in y0.items()})
    return simulate(model, scenario_from_text(text))


def test_linear_response_matches_the_nonlinear_run_to_second_order_in_amplitude(bus):
    """From rest with stored momentum (an equilibrium), a perturbation a x0 and a
    held input a u: the non-linear run minus the linear response
    x(t) = e^{At} a x0 + int_0^t e^{As} ds B a u is O(a^2) (fitted slope 2)."""
    from fe2flex.cli.demo import pyramid_wheels
    model = bus.select_modes(range(4)).with_wheels(pyramid_wheels())
    point = OperatingPoint.at_state(model, wheel_speed=[300.0, 300.0, 300.0, 300.0])
    sys = linearize(model, point)
    co = sys.coordinates
    rng = np.random.default_rng(7)
    scale = np.array([{"rad": 0.05, "rad/s": 0.02, "m": 1e-3, "m/s": 1e-2}[u] for u in sys.state_units])
    scale[co.x["wheel_speed"]] = 5.0
    x0 = rng.normal(size=sys.nx) * scale
    du = np.zeros(sys.nu)
    du[co.u["gimbal"]] = rng.normal(size=4) * 0.02
    du[co.u["torque"]] = rng.normal(size=3) * 0.5
    amps = np.array([0.01, 0.02, 0.04])
    errors, sizes = [], []
    n = sys.nx
    for a in amps:
        traj = _run_from_linear(model, co, a * x0, a * du)
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n] = sys.A, sys.B @ (a * du)
        step = expm(M * (traj.time[1] - traj.time[0]))       # uniform output times
        lin = [np.concatenate([a * x0, [1.0]])]
        for _ in traj.time[1:]:
            lin.append(step @ lin[-1])
        lin = np.array(lin)[:, :n]
        lay = StateLayout(model.n_modes, model.n_wheels)
        nl = np.array([co.to_linear(lay.pack(quaternion=traj.quaternion[i], omega=traj.omega[i],
                                             eps=traj.eps[i], eps_dot=traj.eps_dot[i],
                                             gimbal_angle=traj.gimbal_angle[i], gimbal_rate=traj.gimbal_rate[i],
                                             wheel_speed=traj.wheel_speed[i]), t)
                       for i, t in enumerate(traj.time)])
        errors.append(np.max(np.abs(nl - lin) / scale))
        sizes.append(np.max(np.abs(lin) / scale))
    slope = np.polyfit(np.log(amps), np.log(errors), 1)[0]
    assert 1.9 <= slope <= 2.1, (slope, errors)
    assert errors[0] < 0.05 * sizes[0], (errors, sizes)    # the linear part is the bulk of the motion


# -- forms ------------------------------------------------------------------------------
def test_modal_form_is_block_diagonal_with_the_same_transfer_function(bus):
    from fe2flex.cli.demo import pyramid_wheels
    model = bus.with_wheels(pyramid_wheels())
    sys = linearize(model, OperatingPoint.at_state(model, wheel_speed=[300.0, 100.0, 300.0, 100.0]),
                    points={"tip": 10})
    m = sys.modal()
    T = m.transform
    np.testing.assert_allclose(T @ m.A @ np.linalg.inv(T), sys.A, atol=1e-8 * np.abs(sys.A).max())
    # every block's eigenvalues are poles of A, and the blocks are small
    sizes = []
    start = 0
    while start < m.nx:
        k = 1
        while start + k < m.nx and np.any(m.A[start:start + k, start + k:] != 0) or \
                (start + k < m.nx and np.any(m.A[start + k:, start:start + k] != 0)):
            k += 1
        sizes.append(k)
        start += k
    off = m.A.copy()
    s = 0
    for k in sizes:
        off[s:s + k, s:s + k] = 0.0
        s += k
    assert np.all(off == 0.0)
    # one block for the eigenvalues at 0 (attitude, gimbal angles and wheel
    # speeds have no restoring force), 2x2 blocks [[sigma, w], [-w, sigma]] else
    lam = sys.poles()
    n0 = int(np.sum(np.abs(lam) <= pole_resolution(sys.A)))
    assert sizes[0] == n0 and set(sizes[1:]) == {2}, (n0, sizes)
    for k in range(len(sizes) - 1):
        b = m.A[n0 + 2 * k:n0 + 2 * k + 2, n0 + 2 * k:n0 + 2 * k + 2]
        assert b[0, 0] == b[1, 1] and b[0, 1] == -b[1, 0] > 0
        assert np.min(np.abs(lam - complex(b[0, 0], b[0, 1]))) <= 1e-9 * abs(b[0, 1])
    for s in (0.7j, 3.0j, 20.0j):
        G = sys.C @ np.linalg.solve(s * np.eye(sys.nx) - sys.A, sys.B)
        Gm = m.C @ np.linalg.solve(s * np.eye(m.nx) - m.A, m.B)
        np.testing.assert_allclose(Gm, G, rtol=1e-7, atol=1e-9 * np.abs(G).max())


def test_python_control_statespace_carries_the_names_and_the_same_response(bus):
    control = pytest.importorskip("control")
    sys = linearize(bus.select_modes(range(4)), points={"tip": 5})
    ss = sys.to_control()
    assert isinstance(ss, control.StateSpace)
    assert list(ss.state_labels) == list(sys.state_names)
    assert list(ss.input_labels) == list(sys.input_names)
    assert list(ss.output_labels) == list(sys.output_names)
    s = 2.0j
    G = sys.C @ np.linalg.solve(s * np.eye(sys.nx) - sys.A, sys.B)
    np.testing.assert_allclose(ss(s), G, rtol=1e-10)


def test_surface_point_output_is_the_mode_shapes_times_eps(bus):
    """u_p = sum_i phi_i(p) eps_i (docs/theory.md §1.2) at the chosen surface point."""
    sys = linearize(bus, points={"tip": 7})
    rows = [sys.index("output", f"tip_{a}") for a in "xyz"]
    x = np.zeros(sys.nx)
    eps = np.linspace(-1e-3, 2e-3, bus.n_modes)
    x[sys.coordinates.x["eps"]] = eps
    np.testing.assert_allclose(sys.C[rows] @ x, eps @ bus.surface.mode_shapes[:, 7, :], rtol=1e-14)


def test_trim_finds_the_centrifugal_static_deflection_of_a_spinning_body():
    """One mode whose G and H are diagonal (no product of inertia appears as it
    deflects) spinning at omega0 about z, O held (no-translation): the modal
    equation's statics -k eps + 1/2 omega^T (G + 2 H eps) omega = 0 (Theta of
    docs/theory.md §3.4 with eps_dot = 0) give eps0 = omega0^2 G_zz / 2 / (k - omega0^2
    H_zz); trimming reaches it and the point is then an equilibrium."""
    k, Gzz, Hzz, w0 = 4.0, 0.3, 0.05, 0.7
    model = FlexModel(mass=10.0, first_moment=np.zeros(3), inertia=np.diag([5.0, 6.0, 7.0]),
                      frequency=[np.sqrt(k) / (2 * np.pi)], modal_mass=[[1.0]], modal_stiffness=[[k]],
                      modal_damping=[[0.01]], L=np.zeros((1, 3)), S=[[0.1, -0.2, 0.0]],
                      G=np.diag([0.1, 0.2, Gzz])[None], P=np.zeros((1, 1, 3)), H=np.diag([0.02, 0.03, Hzz])[None, None])
    point = OperatingPoint.at_state(model, hypotheses="no-translation", omega=[0.0, 0.0, w0])
    assert not linearize(model, point).is_equilibrium
    sys = linearize(model, point, trim=True)
    assert sys.is_equilibrium, sys.equilibrium_message()
    eps0 = w0 ** 2 * Gzz / 2 / (k - w0 ** 2 * Hzz)
    np.testing.assert_allclose(sys.point["eps"], [eps0], rtol=1e-12)


CLOSED_LOOP = """
[initial]
wheel_speed = [300.0, 300.0, 300.0, 300.0]
gimbal_angle = [0.1, -0.2, 0.3, 0.05]
[controller]
{controller}
"""


def test_about_a_closed_loop_scenario_linearises_the_plant_its_controller_commands():
    """With a [controller] table the point's drive is what the controller
    commands (closed_loop.command_scenario): the VSCMG law prescribes gimbal and
    spin accelerations, so those are the inputs, each entering its own rate with
    gain 1 (gammaddot = u, Omegadot = u) and its reaction on the body through the
    torque the same acceleration column of the open-loop model's Jacobian gives;
    law = 'none' with gimbal_command = 'torque' and spin_command = 'none' (a
    Python controller's drive) leaves the gimbal motor torques as inputs and the
    spins undriven (as the scenario drives them: torque)."""
    from fe2flex.cli.demo import pyramid_wheels
    model = FlexModel.rigid(400.0, np.diag([300.0, 250.0, 200.0])).with_wheels(pyramid_wheels())
    sc = scenario_from_text(CLOSED_LOOP.format(controller='steering = "vscmg"'))
    sys = linearize(model, OperatingPoint.from_scenario(model, sc))
    assert sys.is_equilibrium
    for axis, rate in (("gimbal", "gimbal_rate"), ("spin", "wheel_speed")):
        for j in range(4):
            col = sys.B[:, sys.index("input", f"{axis}_acceleration[{j}]")]
            assert col[sys.index("state", f"{rate}[{j}]")] == 1.0
    # the open loop with the same wheels prescribed by [[input]]s is the same plant
    inputs = "".join(f'[[input]]\nwheel = {j}\naxis = "{a}"\nkind = "acceleration"\nvalue = 0.0\n'
                     for a in ("gimbal", "spin") for j in range(4))
    open_sys = linearize(model, OperatingPoint.from_scenario(model, scenario_from_text(
        CLOSED_LOOP.split("[controller]")[0] + inputs)))
    assert open_sys.input_names == sys.input_names
    np.testing.assert_array_equal(open_sys.A, sys.A)
    np.testing.assert_array_equal(open_sys.B, sys.B)
    py = linearize(model, OperatingPoint.from_scenario(model, scenario_from_text(CLOSED_LOOP.format(
        controller='law = "none"\ngimbal_command = "torque"\nspin_command = "none"'))))
    assert [n for n in py.input_names if n.startswith(("gimbal", "spin"))] == \
        [f"gimbal_torque[{j}]" for j in range(4)] + [f"spin_torque[{j}]" for j in range(4)]
