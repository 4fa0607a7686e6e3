"""The linear model's files (schemas/linear-v1.json, schemas/linear.md; MATLAB
.mat) and `fe2flex linearize` at the command line: round trips, reads with bare
h5py and scipy.io by the documented names, bad input as one line."""
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.io import loadmat
from scipy.linalg import expm

from fe2flex.control import OperatingPoint, linearize
from fe2flex.control.matfile import write_mat
from fe2flex.control.statespace import pole_resolution
from fe2flex.formats.schema import schema_text
from fe2flex.h5.linear import linear_spec, read_linear, write_linear

from cli_helpers import assert_one_line_error, run
from model_factory import point_cloud_model

ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def model():
    """Four modes, a reaction wheel, a CMG and a VSCMG, a surface mesh."""
    return point_cloud_model(np.random.default_rng(4), n_points=8, N=4, K=3)


@pytest.fixture(scope="module")
def model_file(model, tmp_path_factory):
    path = tmp_path_factory.mktemp("lin") / "m.h5"
    model.save(path)
    return path


def spinning(model):
    return OperatingPoint.at_state(model, omega=[0.01, -0.02, 0.03], wheel_speed=[100.0, 200.0, -50.0])


def assert_same_system(a, b):
    for k in ("A", "B", "C", "D", "x_dot0"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)
    for k in ("state", "input", "output"):
        for part in ("names", "units", "descriptions"):
            assert tuple(getattr(a, f"{k}_{part}")) == tuple(getattr(b, f"{k}_{part}")), (k, part)
    assert a.form == b.form and a.attitude == b.attitude
    assert a.equilibrium_message() == b.equilibrium_message()


@pytest.mark.parametrize("modal", [False, True])
def test_hdf5_round_trip_keeps_every_matrix_name_and_the_point(model, tmp_path, modal):
    sys = linearize(model, spinning(model), points={"corner": 2}, translation=True, modal=modal)
    write_linear(sys, tmp_path / "l.h5")
    back = read_linear(tmp_path / "l.h5")
    assert_same_system(sys, back)
    if modal:
        np.testing.assert_array_equal(back.transform, sys.transform)
        assert back.physical_names == sys.physical_names
    for k in ("omega", "wheel_speed", "quaternion", "gimbal_value"):
        np.testing.assert_array_equal(back.point[k], sys.point[k])
    assert back.point["gimbal_mode"] == sys.point["gimbal_mode"]


def test_hdf5_file_reads_with_bare_h5py_by_the_documented_names(model, tmp_path):
    sys = linearize(model, spinning(model), points={"corner": 2})
    write_linear(sys, tmp_path / "l.h5")
    spec = linear_spec()
    sizes = {"nx": sys.nx, "nu": sys.nu, "ny": sys.ny, "N": model.n_modes, "K": model.n_wheels}
    assert set(spec.symbols) == set(sizes)
    with h5py.File(tmp_path / "l.h5", "r") as f:
        assert f.attrs["format"] == b"fe2flex-linear"     # fixed-length ASCII: bytes in h5py
        np.testing.assert_array_equal(f["/system/A"][()], sys.A)
        names = [s.decode() for s in f["/states/name"][()]]
        assert names[:6] == ["theta_x", "theta_y", "theta_z", "omega_x", "omega_y", "omega_z"]
        outputs = [s.decode() for s in f["/outputs/name"][()]]
        k = outputs.index("corner_x")
        assert outputs[k:k + 3] == ["corner_x", "corner_y", "corner_z"]
        assert outputs[k + 3:] == ["gimbal_angle[1]", "gimbal_angle[2]", "wheel_speed[0]", "wheel_speed[2]"]
        for d in spec.datasets:
            if d.group.path == "/modal":
                assert d.path not in f
                continue
            assert f[d.path].attrs["units"].decode() == d.units, d.path
            assert f[d.path].shape == tuple(sizes.get(s, s) for s in d.shape), d.path
        for a in spec.root_attributes:
            assert a["name"] in f.attrs, a["name"]
        assert "not an equilibrium" in f.attrs["equilibrium"].decode()


def test_linear_document_is_generated_from_its_schema():
    from fe2flex.formats.schema_doc import render
    assert schema_text("linear.md") == render("linear-v1.json"), \
        "schemas/linear.md is stale: python -m fe2flex.formats.schema_doc linear-v1.json > schemas/linear.md"


def test_mat_file_holds_double_matrices_and_column_cell_arrays_of_names(model, tmp_path):
    """What MATLAB's `load` then `ss(A, B, C, D, 'StateName', StateName, ...)` needs:
    A..D double matrices of matching sizes, names as n x 1 cell arrays of char."""
    sys = linearize(model, spinning(model), points={"corner": 2})
    write_mat(sys, tmp_path / "l.mat")
    m = loadmat(tmp_path / "l.mat")
    for k in ("A", "B", "C", "D"):
        assert m[k].dtype == np.float64
        np.testing.assert_array_equal(m[k], getattr(sys, k))
    for key, names in (("StateName", sys.state_names), ("InputName", sys.input_names),
                       ("OutputName", sys.output_names), ("StateUnit", sys.state_units)):
        cell = m[key]
        assert cell.dtype == object and cell.shape == (len(names), 1), key
        assert [str(c[0]) for c in cell[:, 0]] == list(names), key
    assert m["x_dot0"].shape == (sys.nx, 1)
    assert str(m["Form"][0]) == "physical"
    point = m["OperatingPoint"][0, 0]
    np.testing.assert_array_equal(point["wheel_speed"].reshape(-1), [100.0, 200.0, -50.0])


# -- the command line -------------------------------------------------------------------
def test_cli_linearizes_at_rest_and_writes_the_hdf5_file(model, model_file, tmp_path):
    out = tmp_path / "l.h5"
    r = run("linearize", model_file, "-o", out)
    assert r.exit_code == 0, r.output + r.stderr
    assert "an equilibrium" in r.stdout and f"wrote {out}" in r.stdout
    back = read_linear(out)
    assert_same_system(back, linearize(model))


def test_cli_at_a_state_file_with_a_point_and_the_modal_form_writes_mat(model, model_file, tmp_path):
    state = tmp_path / "s.toml"
    state.write_text("omega = [0.01, -0.02, 0.03]\nwheel_speed = [100.0, 200.0, -50.0]\n")
    p = model.surface.points[3]
    out = tmp_path / "l.mat"
    r = run("linearize", model_file, "--at", state, "--point", f"p3={p[0]},{p[1]},{p[2]}", "--modal", "-o", out)
    assert r.exit_code == 0, r.output + r.stderr
    assert "point p3: surface point 3" in r.stderr
    assert "not an equilibrium" in r.stdout
    m = loadmat(out)
    expected = linearize(model, spinning(model), points={"p3": 3}, modal=True)
    np.testing.assert_allclose(m["A"], expected.A, rtol=1e-12, atol=1e-15)
    assert [str(c[0]) for c in m["OutputName"][:, 0]][-7:-4] == ["p3_x", "p3_y", "p3_z"]


def test_cli_about_a_scenario_takes_its_state_drive_and_inputs(model, model_file, tmp_path):
    sc = tmp_path / "sc.toml"
    sc.write_text('[initial]\nwheel_speed = [10.0, 20.0, 30.0]\n'
                  '[[input]]\nwheel = 2\naxis = "gimbal"\nkind = "acceleration"\nvalue = 0.0\n')
    out = tmp_path / "l.h5"
    r = run("linearize", model_file, "--about", sc, "-o", out)
    assert r.exit_code == 0, r.output + r.stderr
    back = read_linear(out)
    assert "gimbal_acceleration[2]" in back.input_names and "gimbal_torque[1]" in back.input_names
    assert back.point["gimbal_mode"] == ("acceleration", "torque", "acceleration")


@pytest.mark.parametrize("args, fragments", [
    (("-o", "{tmp}/l.txt"), ("unknown output suffix '.txt'",)),
    (("--about", "{tmp}/a.toml", "--at", "{tmp}/b.toml", "-o", "{tmp}/l.h5"), ("--about and --at",)),
    (("--at", "{tmp}/missing.toml", "-o", "{tmp}/l.h5"), ("missing.toml", "no such state file")),
    (("--at", "{tmp}/bad.toml", "-o", "{tmp}/l.h5"), ("bad.toml", "omega: length 2, expected 3")),
    (("--point", "tip=1,2", "-o", "{tmp}/l.h5"), ("--point", "NAME=X,Y,Z")),
    # millimetres for metres: no surface point within the surface's own size of it
    (("--point", "tip=1500,0,0", "-o", "{tmp}/l.h5"), ("--point tip: the surface point nearest [1500.0, 0.0, 0.0] m",
                                                      "more than the surface's whole size")),
    (("-o", "{model}",), ("is an input (MODEL_FILE)",)),
])
def test_cli_bad_input_is_one_line_and_writes_nothing(model_file, tmp_path, args, fragments):
    (tmp_path / "bad.toml").write_text("omega = [0.0, 1.0]\n")
    args = [a.format(tmp=tmp_path, model=model_file) for a in args]
    before = set(tmp_path.iterdir())
    r = run("linearize", model_file, *args)
    assert_one_line_error(r, *fragments)
    assert set(tmp_path.iterdir()) == before
    assert model_file.exists()


def test_cli_refuses_a_missing_model(tmp_path):
    assert_one_line_error(run("linearize", tmp_path / "none.h5", "-o", tmp_path / "l.h5"), "none.h5", "no such file")


def _octave_with_control():
    """octave-cli, when it and its control package are installed (None otherwise)."""
    import shutil
    import subprocess
    exe = shutil.which("octave-cli")
    if exe is None:
        return None
    done = subprocess.run([exe, "--no-gui", "--norc", "--quiet", "--eval", "pkg load control"], capture_output=True,
                          timeout=120)
    return exe if done.returncode == 0 else None


OCTAVE_CONTROL = _octave_with_control()


@pytest.mark.skipif(OCTAVE_CONTROL is None, reason="GNU Octave with its control package is not installed: "
                    "apt-get install octave octave-control (CI installs them)")
def test_mat_file_is_an_ss_system_with_its_names_in_octaves_control_package(model, tmp_path):
    """The issue's use as written: `load LIN.mat; sys = ss(A, B, C, D, 'StateName',
    StateName, 'InputName', InputName, 'OutputName', OutputName)` in GNU Octave's
    control package (MATLAB's Control System Toolbox API): the names come
    through, and its poles and its 1 s step response (c2d, zero-order hold) are
    numpy's (eigenvalues of A; the expm of the augmented matrix)."""
    import subprocess
    sys = linearize(model, spinning(model), points={"corner": 2})
    write_mat(sys, tmp_path / "l.mat")
    script = ("load l.mat; pkg load control; "
              "sys = ss(A, B, C, D, 'StateName', StateName, 'InputName', InputName, 'OutputName', OutputName); "
              "printf('%s|%s|%s\\n', sys.stname{end}, sys.inname{1}, sys.outname{end}); "
              "p = sort(abs(pole(sys))); printf('%.17g\\n', p); "
              "sd = c2d(sys, 1.0, 'zoh'); printf('%.17g\\n', sd.c * sd.b(:, 1) + sd.d(:, 1));")
    done = subprocess.run([OCTAVE_CONTROL, "--no-gui", "--norc", "--quiet", "--eval", script], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.split()
    assert lines[0] == f"{sys.state_names[-1]}|{sys.input_names[0]}|{sys.output_names[-1]}"
    got = np.array([float(v) for v in lines[1:1 + sys.nx]])
    # to the resolution poles are told apart by (a defective pair at the origin spreads by ~sqrt(eps))
    np.testing.assert_allclose(got, np.sort(np.abs(sys.poles())), rtol=0, atol=pole_resolution(sys.A))
    # x(1) = Phi x(0) + Gamma u for a unit step on input 0 from x = 0: y(1) = C Gamma + D
    n = sys.nx
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = sys.A, sys.B[:, 0]
    gamma = expm(M)[:n, n]
    want = sys.C @ gamma + sys.D[:, 0]
    np.testing.assert_allclose(np.array([float(v) for v in lines[1 + n:]]), want, rtol=1e-8,
                               atol=1e-10 * max(1.0, np.abs(want).max()))
