"""Every TOML input (scenario, sweep spec, build spec, wheel file, state file) is
read by one reader (fe2flex.formats.key_table.read_text): a missing file, a
directory, a file that is not UTF-8 text or one that cannot be read each give the
same one line naming the file and what it should be, in the library and at the
command line."""
from __future__ import annotations

import os

import pytest

from cli_helpers import assert_one_line_error, run
from fe2flex.errors import ScenarioError, SpecError
from fe2flex.simulation.scenario import load_scenario
from fe2flex.sweep.spec import load_plan

LOADERS = [(load_scenario, ScenarioError, "scenario file"), (load_plan, SpecError, "sweep spec (TOML)")]


def bad_inputs(tmp_path):
    """(path, the message's words) for each way a text input can be wrong."""
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b"# d\xe9part\nduration = 1\n")      # Latin-1 e-acute: byte 3 starts no UTF-8 character
    return [(tmp_path / "absent.toml", "no such {what}"), (tmp_path, "is a directory, expected a {what}"),
            (latin, "not UTF-8 text (invalid continuation byte at byte 3), expected a {what}")]


@pytest.mark.parametrize("loader, error, what", LOADERS)
def test_each_loader_names_the_file_and_what_it_should_be(loader, error, what, tmp_path):
    for path, words in bad_inputs(tmp_path):
        with pytest.raises(error) as e:
            loader(path)
        assert str(e.value) == f"{path}: {words.format(what=what)}"


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads a file whatever its mode")
def test_an_unreadable_scenario_says_it_cannot_be_read(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text("[simulation]\nduration = 1\n")
    p.chmod(0)
    with pytest.raises(ScenarioError, match=r"s.toml: cannot read the scenario file \(Permission denied\)"):
        load_scenario(p)


def test_the_command_line_gives_the_same_line_for_a_scenario_and_a_sweep_spec(tmp_path):
    from model_factory import point_cloud_model
    import numpy as np
    model = tmp_path / "m.h5"
    point_cloud_model(np.random.default_rng(0), N=1, K=0).save(model)
    for path, words in bad_inputs(tmp_path):
        if path.is_dir():               # click's FILE type says so first, in its own words
            assert_one_line_error(run("simulate", model, "-s", path, "-q"), f"{path}' is a directory")
            continue
        assert_one_line_error(run("simulate", model, "-s", path, "-q"),
                              f"{path}: {words.format(what='scenario file')}")
        assert_one_line_error(run("sweep", path, "-o", tmp_path / "out.h5"),
                              f"{path}: {words.format(what='sweep spec (TOML)')}")
    assert not (tmp_path / "out.h5").exists()
