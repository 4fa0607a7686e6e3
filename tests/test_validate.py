"""`fe2flex validate`: exit 0 on a good file; each broken rule of the format or the
physics gives a line naming the dataset, and a non-zero exit."""
import h5py
import numpy as np
import pytest

from cli_helpers import assert_one_line_error, run
from fe2flex.cli.exit_codes import EXIT_INVALID
from model_factory import point_cloud_model


@pytest.fixture
def good(tmp_path):
    path = tmp_path / "m.h5"
    point_cloud_model(np.random.default_rng(7), N=3, K=2).save(path)
    return path


def _edit(path, name, fn):
    with h5py.File(path, "r+") as f:
        data = f[name][()]
        attrs = dict(f[name].attrs)
        del f[name]
        new = fn(np.array(data))
        if new is not None:
            f[name] = new
            for k, v in attrs.items():
                f[name].attrs[k] = v


def test_good_model_is_valid(good):
    r = run("validate", good)
    # the whole line: "valid" alone would also match "INVALID"
    assert r.exit_code == 0 and r.stdout.splitlines() == [f"{good}: valid fe2flex-model"] and r.stderr == ""


def test_validate_json_says_valid_or_lists_the_problems(good):
    import json
    r = run("validate", "--json", good)
    assert r.exit_code == 0 and json.loads(r.stdout) == {"file": str(good), "valid": True, "problems": []}
    _edit(good, "/modes/L", lambda a: None)
    r = run("validate", "--json", good)
    assert r.exit_code == EXIT_INVALID
    got = json.loads(r.stdout)
    assert got["valid"] is False and any("/modes/L" in p for p in got["problems"])
    assert r.stderr.strip().splitlines() == [f"fe2flex: {good}: INVALID, {len(got['problems'])} problem"
                                             + "s" * (len(got["problems"]) > 1)]


def _break_H(a):
    a[0, 1, 0, 2] += 1.0
    return a


def _break_P(a):
    a[1, 2, 0] += 1.0
    return a


def _asym(a):
    a = a.copy()
    if a.ndim == 3:
        a[0, 0, 1] += 1.0
    else:
        a[0, 1] += 1.0
    return a


def _not_pd(a):
    return -np.abs(a)


BREAKS = {
    "H not transposed-symmetric": ("/modes/H", _break_H, "H_ik^T != H_ki"),
    "P not antisymmetric": ("/modes/P", _break_P, "P_ik != -P_ki"),
    "G not symmetric": ("/modes/G", _asym, "G[0] not symmetric"),
    "J not symmetric": ("/structure/inertia", _asym, "J not symmetric"),
    "J not positive definite": ("/structure/inertia", lambda a: -a, "not positive definite"),
    "J breaks triangle inequality": ("/structure/inertia", lambda a: np.diag([1.0, 1.0, 3.0]), "triangle inequality"),
    "modal mass not positive definite": ("/modes/modal_mass", _not_pd, "m not positive definite"),
    "modal stiffness not semidefinite": ("/modes/modal_stiffness", _not_pd, "k not positive semidefinite"),
    "frequency not from k and m": ("/modes/frequency", lambda a: a * 1.01, "but k and m give"),
    "negative frequency": ("/modes/frequency", lambda a: -a, "negative value"),
    "NaN": ("/modes/L", lambda a: np.where(np.arange(a.size).reshape(a.shape) == 4, np.nan, a), "non-finite value nan at index (1, 1)"),
    "missing dataset": ("/modes/S", lambda a: None, "/modes/S: missing required dataset"),
    "wrong shape": ("/modes/S", lambda a: a[:2], "/modes/S: axis 0 has length 2, but N = 3"),
    "wheel axis not unit": ("/actuators/wheels/spin_axis", lambda a: 2 * a, "row 0 has norm 2"),
    "wheel index inconsistent": ("/actuators/wheels/Iws", lambda a: a[:1], "/actuators/wheels/Iws: axis 0 has length 1, but K = 2"),
}


@pytest.mark.parametrize("case", sorted(BREAKS))
def test_broken_rule_is_reported_with_its_dataset(case, good):
    name, fn, fragment = BREAKS[case]
    _edit(good, name, fn)
    r = run("validate", good)
    assert r.exit_code == EXIT_INVALID
    lines = r.stderr.strip().splitlines()
    hits = [line for line in lines if fragment in line]
    assert hits, (fragment, lines)
    assert name.split("/")[-1] in hits[0] or name.rsplit("/", 1)[0] in hits[0]
    assert lines[-1].endswith(("problem", "problems"))
    assert "Traceback" not in r.stderr


def test_missing_units_attribute_is_a_problem(good):
    with h5py.File(good, "r+") as f:
        del f["/modes/L"].attrs["units"]
    r = run("validate", good)
    assert r.exit_code == EXIT_INVALID
    assert "/modes/L: no 'units' attribute (expected 'kg')" in r.stderr


def test_load_refuses_a_file_that_validate_rejects(good):
    _edit(good, "/modes/S", lambda a: a[:2])
    r = run("inspect", good)
    assert_one_line_error(r, "/modes/S", "axis 0 has length 2")


# -- files that are not models at all: one line, exit 1, for every command that reads one


def _not_hdf5(tmp_path, good):
    p = tmp_path / "notes.h5"
    p.write_text("these are not the arrays you are looking for\n")
    return p, ["not an HDF5 file"]


def _truncated(tmp_path, good):
    p = tmp_path / "cut.h5"
    data = good.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    return p, ["cut.h5"]


def _other_program(tmp_path, good):
    p = tmp_path / "other.h5"
    with h5py.File(p, "w") as f:
        f["temperature"] = np.arange(3.0)
    return p, ["not an fe2flex-model file", "no 'format' attribute"]


def _missing(tmp_path, good):
    return tmp_path / "absent.h5", ["absent.h5", "no such file"]


@pytest.mark.parametrize("command", ["validate", "inspect"])
@pytest.mark.parametrize("maker", [_not_hdf5, _truncated, _other_program, _missing],
                         ids=["not-hdf5", "truncated", "other-program", "missing"])
def test_a_file_that_is_not_a_model_is_one_line_and_exit_1(command, maker, tmp_path, good):
    path, fragments = maker(tmp_path, good)
    assert_one_line_error(run(command, path), *fragments, code=1)


@pytest.mark.parametrize("fill", [0x00, 0xFF])
def test_a_damaged_file_is_a_problem_or_one_line_never_an_internal_error(fill, tmp_path, good):
    # a file that opens but whose object headers, B-trees or strings are overwritten:
    # h5py raises RuntimeError, KeyError, OSError or the text fails to decode, by
    # where the damage falls; each is the file's fault (exit 1 or 2), not fe2flex's (3)
    data = good.read_bytes()
    damaged = tmp_path / "damaged.h5"
    caught = set()
    for start in range(0, len(data), 1024):
        damaged.write_bytes(data[:start] + bytes([fill]) * 512 + data[start + 512:])
        for command in ("validate", "inspect"):
            r = run(command, damaged)
            assert r.exit_code in (0, 1, EXIT_INVALID), (start, command, r.stderr)
            assert "Traceback" not in r.stderr
            if r.exit_code == 1:
                assert_one_line_error(r, "damaged.h5")
            caught.add(r.exit_code)
    assert caught >= {1, EXIT_INVALID}       # the sweep reached the file's structure


def test_a_model_of_zero_mass_is_refused_by_inspect_and_reported_by_validate(good):
    _edit(good, "/structure/mass", lambda a: 0.0 * a)
    assert_one_line_error(run("inspect", good), "structure.mass: 0 kg, expected > 0")
    r = run("validate", good)
    assert r.exit_code == EXIT_INVALID and "/structure/mass: 0 kg, expected > 0" in r.stderr


def test_a_defect_inside_fe2flex_is_one_line_with_exit_3(good, monkeypatch):
    # a bug (here: a checker that divides by zero) must not print a traceback at
    # the command line either; FE2FLEX_DEBUG=1 brings it back for developers
    import fe2flex.h5.validate as validation
    from fe2flex.cli.exit_codes import EXIT_INTERNAL

    def broken(path):
        return 1 / 0
    monkeypatch.setattr(validation, "validate_file", broken)
    r = run("validate", good)
    assert r.exit_code == EXIT_INTERNAL
    assert r.stderr.strip().startswith("fe2flex: internal error: ZeroDivisionError")
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
