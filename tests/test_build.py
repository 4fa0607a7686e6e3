"""`fe2flex build`: the shipped specs give their papers' numbers; bad specs give one
line naming the key and write nothing."""
from pathlib import Path

import h5py
import numpy as np
import pytest

import fe2flex
from cli_helpers import assert_one_line_error, run

SAMPLES = Path(__file__).resolve().parents[1] / "sample_meshes"

# docs/theory.md §7.5, Di Gennaro's numbers
DG_J = [[350, 3, 4], [3, 270, 10], [4, 10, 190]]
DG_W = [0.7681, 1.1038, 1.8733, 2.5496]
DG_ZETA = [0.0056, 0.0086, 0.013, 0.025]
DG_S = [[6.45637, 1.27814, 2.15629], [-1.25819, 0.91756, -1.67264],
        [1.11687, 2.48901, -0.83674], [1.23637, -2.6581, -1.12503]]


def test_di_gennaro_build_validates_and_carries_di_gennaros_numbers(tmp_path):
    out = tmp_path / "dg.h5"
    r = run("build", SAMPLES / "di_gennaro.toml", "-o", out)
    assert r.exit_code == 0, r.stderr
    assert run("validate", out).exit_code == 0
    with h5py.File(out, "r") as f:
        np.testing.assert_array_equal(f["/structure/inertia"][()], DG_J)
        np.testing.assert_allclose(2 * np.pi * f["/modes/frequency"][()], DG_W, rtol=1e-15)
        np.testing.assert_array_equal(f["/modes/S"][()], DG_S)
        np.testing.assert_array_equal(f["/modes/modal_mass"][()], np.eye(4))
        np.testing.assert_allclose(np.diag(f["/modes/modal_stiffness"][()]), np.square(DG_W), rtol=1e-14)
        np.testing.assert_allclose(np.diag(f["/modes/modal_damping"][()]),
                                   2 * np.array(DG_ZETA) * DG_W, rtol=1e-14)
        assert [k.decode() for k in f["/actuators/wheels/kind"][()]] == ["rw"] * 3
        np.testing.assert_array_equal(f["/actuators/wheels/spin_axis"][()], np.eye(3))
        np.testing.assert_array_equal(f["/actuators/wheels/Iws"][()], [0.1] * 3)
    m = fe2flex.load(out)
    np.testing.assert_allclose(m.damping_ratio, DG_ZETA, rtol=1e-14)
    shown = run("inspect", out).stdout
    assert "0.7681" in shown and "350" in shown and "0.0056" in shown


def test_pyramid_gimbal_axes_are_skewed_54_74_degrees_from_z(tmp_path):
    out = tmp_path / "p.h5"
    assert run("build", SAMPLES / "vscmg_pyramid.toml", "-o", out, "-q").exit_code == 0
    assert run("validate", out).exit_code == 0
    m = fe2flex.load(out)
    assert m.n_modes == 0 and m.wheels.kind == ("vscmg",) * 4
    beta = np.degrees(np.arccos(m.wheels.gimbal_axis[:, 2]))
    np.testing.assert_allclose(beta, 54.74, atol=1e-4)
    # spin axes orthogonal to their gimbal axes exactly after build's projection
    np.testing.assert_allclose(np.einsum("ij,ij->i", m.wheels.gimbal_axis, m.wheels.spin_axis), 0, atol=1e-15)


def test_wheel_masses_not_included_are_added_as_point_masses(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text("""
[structure]
mass = 10.0
inertia = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
wheel_masses_included = false
[[wheel]]
kind = "rw"
position = [0.0, 0.0, 2.0]
spin_axis = [1.0, 0.0, 0.0]
mass = 3.0
Iws = 0.01
""")
    assert run("build", spec, "-o", tmp_path / "s.h5", "-q").exit_code == 0
    m = fe2flex.load(tmp_path / "s.h5")
    assert m.mass == 13.0
    np.testing.assert_array_equal(m.first_moment, [0, 0, 6.0])
    np.testing.assert_array_equal(np.diag(m.inertia), [1 + 3 * 4, 1 + 3 * 4, 1])  # m d^2 about x and y


BAD_SPECS = {
    "typo in a key": ("[structure]\nmass = 1.0\ninertia = [[1,0,0],[0,1,0],[0,0,1]]\n[modes]\nfrequncy = [1.0]\n",
                      ["[modes].frequncy: unknown key (did you mean 'frequency'?)"]),
    "wrong type": ("[structure]\nmass = \"heavy\"\ninertia = [[1,0,0],[0,1,0],[0,0,1]]\n",
                   ["[structure].mass", "expected a number"]),
    "wrong length": ("[structure]\nmass = 1.0\ninertia = [[1,0,0],[0,1,0],[0,0,1]]\n"
                     "[modes]\nfrequency = [1.0, 2.0]\nS = [[1.0, 0.0, 0.0]]\n",
                     ["[modes].S", "shape (1, 3), expected (2, 3)"]),
    "not TOML": ("[structure\nmass = 1\n", ["not valid TOML"]),
    "missing structure": ("[modes]\nfrequency = [1.0]\n", ["missing required table [structure]"]),
    "unknown wheel kind": ("[structure]\nmass = 1.0\ninertia = [[1,0,0],[0,1,0],[0,0,1]]\n"
                           "[[wheel]]\nkind = \"flywheel\"\nspin_axis = [1,0,0]\nIws = 0.1\n",
                           ["[[wheel]] #1 .kind", "'flywheel' is not one of rw, cmg, vscmg"]),
    "impossible inertia": ("[structure]\nmass = 1.0\ninertia = [[1,0,0],[0,1,0],[0,0,3]]\n",
                           ["/structure/inertia", "triangle inequality"]),
}


@pytest.mark.parametrize("case", sorted(BAD_SPECS))
def test_bad_spec_is_one_line_naming_the_key_and_writes_nothing(case, tmp_path):
    text, fragments = BAD_SPECS[case]
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    out = tmp_path / "out.h5"
    r = run("build", spec, "-o", out)
    assert_one_line_error(r, *fragments)
    assert r.stderr.startswith(f"fe2flex: error: {spec}: "), r.stderr      # the file, then the place in it
    assert list(tmp_path.iterdir()) == [spec]


@pytest.mark.parametrize("text, fragment", [
    ('[[wheel]]\nkind = "rw"\nposition = [0.0, 0.0]\nspin_axis = [1, 0, 0]\nIws = 0.1\n',
     "[[wheel]] #1 .position: shape (2,), expected (3,)"),
    ("[structure]\nmass = 1.0\n", "unknown key 'structure'; a wheel file holds only [[wheel]] tables"),
])
def test_a_bad_wheel_file_is_one_line_naming_the_file_and_the_key(text, fragment, tmp_path):
    model = tmp_path / "m.h5"
    assert run("build", SAMPLES / "di_gennaro.toml", "-o", model, "-q").exit_code == 0
    wheels = tmp_path / "w.toml"
    wheels.write_text(text)
    r = run("mount-wheels", model, wheels, "-o", tmp_path / "out.h5")
    assert_one_line_error(r, f"fe2flex: error: {wheels}: {fragment}")
    assert not (tmp_path / "out.h5").exists()


def test_missing_spec_file_is_one_line(tmp_path):
    assert_one_line_error(run("build", tmp_path / "nope.toml", "-o", tmp_path / "o.h5"),
                          "nope.toml", "no such build spec")


def test_output_into_a_missing_directory_is_one_line(tmp_path):
    r = run("build", SAMPLES / "di_gennaro.toml", "-o", tmp_path / "no" / "dg.h5")
    assert_one_line_error(r, "cannot write, the directory", "does not exist")
