"""Bad inputs as a new user types them, across commands: each one line naming
what and where, exit 1, nothing written (found by trying every command with a
missing file, a directory, a wrong kind of file)."""
from __future__ import annotations

import pytest

from cli_helpers import assert_one_line_error, read_only_dir, run


@pytest.mark.parametrize("command", ["validate", "inspect", "simulate", "sweep-report"])
def test_a_missing_file_is_named_as_missing(command, tmp_path):
    # sweep-report said "not an HDF5 file" of a file that is not there
    assert_one_line_error(run(command, tmp_path / "nope.h5"), f"{tmp_path / 'nope.h5'}: no such file")
    assert list(tmp_path.iterdir()) == []


@pytest.fixture
def invalid_model(tmp_path):
    """A model `validate` rejects: one modal stiffness negative (k not semidefinite)."""
    import h5py
    import numpy as np
    from model_factory import point_cloud_model
    path = tmp_path / "bad.h5"
    point_cloud_model(np.random.default_rng(2), N=2, K=0).save(path)
    with h5py.File(path, "r+") as f:
        k = f["/modes/modal_stiffness"][()]
        k[0, 0] = -k[0, 0]
        f["/modes/modal_stiffness"][...] = k
    assert run("validate", path).exit_code == 2
    return path


@pytest.mark.parametrize("command, out", [("linearize", "lin.h5"), ("export", "e42"), ("mount-wheels", "w.h5")])
def test_a_model_validate_rejects_is_refused_by_linearize_export_and_mount_wheels_unless_forced(
        command, out, invalid_model, tmp_path):
    # as simulate does: a linear model, a 42 flex file of it or the model with wheels
    # (which validate rejects in turn) would not mean anything
    from pathlib import Path
    target = tmp_path / out
    if command == "export":
        target.mkdir()
        args = ("export", invalid_model, "--to", "42", "-o", target)
    elif command == "mount-wheels":
        wheels = Path(__file__).resolve().parents[1] / "sample_meshes" / "wheels" / "vscmg_pyramid.toml"
        args = ("mount-wheels", invalid_model, wheels, "-o", target)
    else:
        args = ("linearize", invalid_model, "-o", target)
    verb = {"linearize": "linearise", "export": "export", "mount-wheels": "mount wheels on"}[command]
    assert_one_line_error(run(*args), f"{invalid_model}: fails `fe2flex validate`: /modes/modal_stiffness: k not "
                                      f"positive semidefinite", f"give --force to {verb} it anyway")
    assert not target.exists() or list(target.iterdir()) == []
    r = run(*args, "--force", "-q")
    assert r.exit_code == 0, r.stderr
    assert "warning: " in r.stderr and "(going on: --force)" in r.stderr
    assert target.exists() and (target.is_file() or list(target.iterdir()))


@pytest.mark.parametrize("option", ["--states", "--rrd", "--report"])
def test_an_output_the_os_refuses_is_refused_before_the_run(option, tmp_path, monkeypatch):
    # the run (minutes, hours) used to go first and end in "cannot write"
    import importlib
    import numpy as np
    from model_factory import point_cloud_model

    def started(*a, **k):
        raise AssertionError("the run started")
    monkeypatch.setattr(importlib.import_module("fe2flex.simulation.run"), "simulate", started)
    point_cloud_model(np.random.default_rng(4), N=2, K=0).save(tmp_path / "m.h5")
    out = read_only_dir(tmp_path) / "out.file"
    assert_one_line_error(run("simulate", tmp_path / "m.h5", option, out, "-q"),
                          f"{out}: cannot write: Permission denied")


def test_an_input_of_rigid_body_modes_only_is_refused_unless_a_rigid_model_is_asked_for():
    # an F06 cut after its first (rigid) eigenvector gave a model with no modes, exit 0:
    # the input itself has no flexible mode, which is no selection's doing
    import numpy as np
    from fe2flex.errors import ParameterError
    from fe2flex.extraction.selection import select_modes
    with pytest.raises(ParameterError) as e:
        select_modes([1, 2, 3], np.zeros(3), np.ones(3, bool), source="run.f06")
    assert e.value.parameter == "allow_rigid"
    assert str(e.value) == ("allow_rigid: every mode of run.f06 (1-3) is a rigid-body mode: the model would "
                            "have no modes; ask for a rigid model explicitly")
    sel = select_modes([1, 2, 3], np.zeros(3), np.ones(3, bool), allow_rigid=True, source="run.f06")
    assert sel.kept == [] and sel.warnings == ["the input has no flexible mode: the model is rigid (as asked)"]


def test_inspect_shows_a_model_validate_rejects_and_warns_that_it_does(invalid_model):
    # its figures are printed (inspect is how one looks at a broken file) but said to be of an unsound model
    r = run("inspect", invalid_model)
    assert r.exit_code == 0 and r.stdout.startswith("source: ")
    (line,) = r.stderr.splitlines()
    assert line.startswith(f"warning: {invalid_model}: /modes/modal_stiffness: k not positive semidefinite")
    assert line.endswith(") (fails `fe2flex validate`)")
