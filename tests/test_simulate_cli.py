"""`fe2flex simulate`: outputs, the --check exit code, the studies, and one-line
errors for scenarios that are malformed or do not fit the model."""
import json
from dataclasses import replace

import h5py
import numpy as np
import pytest

from fe2flex.cli.exit_codes import EXIT_INVALID

from cli_helpers import assert_one_line_error, run
from model_factory import point_cloud_model



@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    m = point_cloud_model(np.random.default_rng(7), n_points=10, N=3, K=2, zeta=0.01)
    m = replace(m, wheels=replace(m.wheels, kind=("vscmg", "vscmg")))
    path = tmp_path_factory.mktemp("sim") / "m.h5"
    m.save(path)
    return path


SCENARIO = """
[simulation]
duration = 2.0
output_step = 0.1
rtol = 1e-10
atol = 1e-12
[initial]
omega = [0.05, 0.02, -0.03]
eps = [0.01, 0.0, 0.0]
wheel_speed = [30.0, -20.0]
[[input]]
wheel = 0
axis = "gimbal"
kind = "torque"
profile = "sine"
amplitude = 0.01
frequency = 0.5
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_simulate_writes_states_rrd_and_report_and_passes_its_checks(model_file, tmp_path):
    sc = write(tmp_path, SCENARIO)
    out = tmp_path / "states.h5", tmp_path / "run.rrd", tmp_path / "report.json"
    r = run("simulate", model_file, "--scenario", sc, "--states", out[0], "--rrd", out[1],
            "--report", out[2], "--check")
    assert r.exit_code == 0, r.output + r.stderr
    assert "PASS" in r.stdout and "E - E0 - W" in r.stdout and "RHS evaluations" in r.stdout
    for p in out:
        assert p.exists() and p.stat().st_size > 0
    rep = json.loads(out[2].read_text())
    assert rep["passed"] is True and rep["run"]["n_rhs"] > 0
    assert {c["name"] for c in rep["checks"]} == {"angular_momentum", "linear_momentum", "energy"}
    with h5py.File(out[0]) as f:
        assert f["time"].shape == (21,) and f["state/omega"].shape == (21, 3)


def test_check_exits_2_when_a_threshold_fails(model_file, tmp_path):
    sc = write(tmp_path, SCENARIO.replace("atol = 1e-12", "atol = 1e-12\ncheck_energy = 1e-300"))
    r = run("simulate", model_file, "--scenario", sc, "--check")
    assert r.exit_code == EXIT_INVALID == 2
    assert "FAIL" in r.stdout
    # without --check the same run reports the failure and exits 0
    assert run("simulate", model_file, "--scenario", sc).exit_code == 0


def test_truncation_and_compare_tables_are_reported(model_file, tmp_path):
    sc = write(tmp_path, SCENARIO)
    rp = tmp_path / "r.json"
    r = run("simulate", model_file, "--scenario", sc, "--truncation", "0,1,2,8,all",
            "--compare", "full,rigid,no-translation", "--report", rp, "--quiet")
    assert r.exit_code == 0, r.stderr
    assert r.stdout == ""
    rep = json.loads(rp.read_text())
    assert [row["n"] for row in rep["truncation"]] == [0, 1, 2, 3]
    full = rep["truncation"][-1]
    assert full["omega_error"] == 0.0 and full["attitude_error"] == 0.0
    assert rep["truncation"][0]["omega_error"] > 0          # dropping every mode changes the response
    assert any("8 modes skipped" in n for n in rep["notes"])
    assert [row["hypotheses"] for row in rep["compare"]] == ["full", "rigid", "no-translation"]
    assert rep["compare"][0]["omega_error"] == 0.0 and rep["compare"][1]["omega_error"] > 0


def test_warnings_and_notes_go_to_stderr_and_json_stays_one_document(model_file, tmp_path):
    # a modal amplitude far beyond the linear range (docs/theory.md: the model is
    # linear in eps) is a warning; an asked-for mode count above N a note: both for
    # the person at the terminal, on stderr; stdout is the report (or the JSON)
    sc = write(tmp_path, SCENARIO.replace("eps = [0.01, 0.0, 0.0]", "eps = [0.8, 0.0, 0.0]"))
    r = run("simulate", model_file, "-s", sc, "--truncation", "1,8")
    assert r.exit_code == 0, r.stderr
    assert "linear range" in r.stdout and "warning" not in r.stdout.lower() and "note:" not in r.stdout
    err = r.stderr.splitlines()
    assert any(x.startswith("warning: deformation leaves the linear range: ") for x in err), r.stderr
    assert "note: --truncation: 8 modes skipped, the model has N = 3" in err, r.stderr
    r = run("simulate", model_file, "-s", sc, "--json")
    doc = json.loads(r.stdout)
    assert doc["warnings"] and any(x == f"warning: {doc['warnings'][0]}" for x in r.stderr.splitlines())
    r = run("simulate", model_file, "-s", sc, "--truncation", "1,8", "-q")
    assert r.stdout == "" and "note:" not in r.stderr and "warning: deformation" in r.stderr


def test_without_scenario_runs_the_default_free_drift(model_file):
    r = run("simulate", model_file, "--check")
    assert r.exit_code == 0, r.stderr
    assert "free drift" in r.stderr


@pytest.mark.parametrize("text, fragments", [
    (SCENARIO.replace("wheel = 0", "wheel = 5"), ["[[input]] #1 .wheel: 5 out of range 0..1"]),
    (SCENARIO.replace("eps = [0.01, 0.0, 0.0]", "eps = [0.01, 0.0]"),
     ["[initial].eps: length 2, but the model has N = 3 modes"]),
    (SCENARIO.replace("[initial]", "[initial]\nspin = 3"), ["[initial].spin: unknown key"]),
    (SCENARIO.replace("rtol = 1e-10", "rtol = \"small\""), ["[simulation].rtol: expected a number"]),
])
def test_bad_scenario_is_a_one_line_error(model_file, tmp_path, text, fragments):
    r = run("simulate", model_file, "--scenario", write(tmp_path, text))
    assert_one_line_error(r, "s.toml", *fragments)


def test_bad_study_lists_are_one_line_errors(model_file, tmp_path):
    sc = write(tmp_path, SCENARIO)
    assert_one_line_error(run("simulate", model_file, "-s", sc, "--compare", "full,stiff"), "--compare", "stiff")
    assert_one_line_error(run("simulate", model_file, "-s", sc, "--truncation", "1,x"), "--truncation", "'x'")
    # without --scenario too: the list is refused before the note about the default run
    assert_one_line_error(run("simulate", model_file, "--compare", "full,stiff"), "--compare", "stiff")
    assert_one_line_error(run("simulate", model_file, "--truncation", "x"), "--truncation", "'x'")


def test_missing_files_are_one_line_errors(model_file, tmp_path):
    assert_one_line_error(run("simulate", tmp_path / "nope.h5"))
    assert_one_line_error(run("simulate", model_file, "-s", tmp_path / "nope.toml"), "nope.toml")


def test_external_torque_makes_the_momentum_checks_not_apply(model_file, tmp_path):
    sc = write(tmp_path, SCENARIO + '[[input]]\nload = "torque"\ndirection = [0, 0, 1]\nvalue = 0.5\n')
    rp = tmp_path / "r.json"
    r = run("simulate", model_file, "-s", sc, "--check", "--report", rp)
    assert r.exit_code == 0, r.stdout
    checks = {c["name"]: c for c in json.loads(rp.read_text())["checks"]}
    assert checks["angular_momentum"]["applies"] is False and checks["angular_momentum"]["drift"] > 1e-3
    assert checks["energy"]["applies"] is True and checks["energy"]["passed"] is True


@pytest.mark.parametrize("integrator, says", [("DOP853", "non-finite trial steps at t = 0 s"),
                                               ("scipy-DOP853", "integration failed at t = 0 s")])
def test_a_run_that_blows_up_is_one_line_on_either_integrator(integrator, says, tmp_path):
    # a torque of 1e305 N m overflows the state within the first step: the run
    # fails, and says so in one line (no numpy warnings, no traceback), exit 1;
    # the compiled loop says that every trial step overflowed (step_loop.py)
    from pathlib import Path
    model = tmp_path / "p.h5"
    pyramid = Path(__file__).resolve().parents[1] / "sample_meshes" / "vscmg_pyramid.toml"
    assert run("build", pyramid, "-o", model, "-q").exit_code == 0
    sc = tmp_path / "blow.toml"
    sc.write_text(f'[simulation]\nduration = 10\nintegrator = "{integrator}"\n'
                  '[[input]]\nload = "torque"\ndirection = [1.0, 0.0, 0.0]\nvalue = 1e305\n')
    states = tmp_path / "s.h5"
    assert_one_line_error(run("simulate", model, "-s", sc, "--states", states), says)
    assert not states.exists()


# -- runs refused up front

def test_a_model_that_validate_rejects_is_refused_unless_forced(tmp_path):
    path = tmp_path / "bad.h5"
    point_cloud_model(np.random.default_rng(7), n_points=10, N=3, K=2).save(path)
    with h5py.File(path, "r+") as f:
        f["/modes/frequency"][0] *= 2          # no longer sqrt(k_00 / m_00)
    sc = write(tmp_path, "[simulation]\nduration = 0.2\noutput_step = 0.1\n")
    r = run("simulate", path, "-s", sc)
    assert_one_line_error(r, "bad.h5: fails `fe2flex validate`: /modes/frequency", "give --force")
    r = run("simulate", path, "-s", sc, "--force", "-q")
    assert r.exit_code == 0, r.stderr
    assert r.stderr.startswith("warning: ") and "/modes/frequency" in r.stderr and r.stdout == ""


@pytest.mark.parametrize("duration, step", [(1e9, 1e-6), (1e300, 1e-300)])
def test_an_output_too_big_for_memory_is_refused_before_it_is_allocated(model_file, tmp_path, duration, step):
    sc = write(tmp_path, f"[simulation]\nduration = {duration}\noutput_step = {step}\n")
    r = run("simulate", model_file, "-s", sc)
    assert_one_line_error(r, "s.toml: [simulation]: duration = ", "output samples",
                          "N = 3 modes and K = 2 wheels", "of memory, more than this machine's",
                          "raise output_step or shorten duration")


def test_the_memory_estimate_is_what_the_run_holds(model_file):
    # the trajectory's arrays plus the states they are computed from (StateLayout)
    import fe2flex
    from fe2flex.dynamics.layout import StateLayout
    from fe2flex.simulation.scenario import scenario_from_text
    model = fe2flex.load(model_file)
    sc = scenario_from_text(SCENARIO)
    traj = fe2flex.simulate(model, sc)
    arrays = [v for v in vars(traj).values() if isinstance(v, np.ndarray)]
    held = sum(a.nbytes for a in arrays) + traj.n_samples * 8 * StateLayout(model.n_modes, model.n_wheels).size
    assert sc.n_output_samples == traj.n_samples == 21
    assert sc.memory_needed(model.n_modes, model.n_wheels) == held


@pytest.mark.parametrize("duration, step", [(2.0, 0.1), (1.0, 0.3), (10.0, 10.0), (0.7, 0.07), (1e3, 1e-3)])
def test_the_sample_count_is_the_number_of_output_times(duration, step):
    from fe2flex.simulation.scenario import scenario_from_text
    sc = scenario_from_text(f"[simulation]\nduration = {duration}\noutput_step = {step}\n")
    assert sc.n_output_samples == len(sc.output_times)
