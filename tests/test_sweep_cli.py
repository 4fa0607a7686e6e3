"""`fe2flex sweep` and `fe2flex sweep-report` at the command line, serially in
this process (--workers 0: the Dask route is tests/test_sweep_cluster.py): bad
specs refused with one line before any run, the report's percentiles equal to
numpy's on the stored metrics read with bare h5py, the worst runs rerun with
`fe2flex simulate` to the same figures, and plots a person can open."""
from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from cli_helpers import assert_one_line_error, run
from sweep_fixtures import CLOSED_LOOP, DISPERSIONS, write_spec

SMALL = DISPERSIONS.replace("structure.inertia", "structure.inertia[2]")


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """A 40-run sweep run once by the CLI: (folder, spec, results)."""
    d = tmp_path_factory.mktemp("cli")
    spec = write_spec(d, SMALL, runs=40, extra='[output]\nhistories = ["omega"]\n')
    r = run("sweep", spec, "--workers", "0", "-o", d / "r.h5")
    assert r.exit_code == 0, r.stderr
    assert "computed 40 now serially" in r.stdout
    return d, spec, d / "r.h5"


def test_the_results_file_reads_with_bare_h5py_by_the_documented_names(swept):
    _, spec, out = swept
    with h5py.File(out, "r") as f:
        assert f.attrs["format"] == b"fe2flex-sweep-results" and f.attrs["format_version"] == b"1.0"
        assert f.attrs["spec"].decode() == spec.read_text()
        assert list(f["runs/status"][()]) == [1] * 40
        assert f["metrics/manoeuvre.peak_rate"].attrs["units"] == b"rad/s"
        assert f["parameters/initial.omega[1]"].attrs["units"] == b"rad/s"
        assert f["parameters/modes.frequency[3]"].attrs["units"] == b"1"
        assert f["histories/omega"].shape == (40, 11, 3) and f["histories/time"].attrs["units"] == b"s"
        assert np.array_equal(f["histories/time"][()], np.arange(11) * 0.02)
        # the parameters are the order the spec gives, expanded element by element
        assert list(f["parameters"])[:6] == ["structure.mass", "structure.inertia[2]"] + [
            f"modes.frequency[{i}]" for i in range(4)]


def test_the_percentiles_equal_numpys_on_the_stored_metrics(swept):
    _, _, out = swept
    r = run("sweep-report", out, "--json")
    assert r.exit_code == 0, r.stderr
    rep = json.loads(r.stdout)
    with h5py.File(out, "r") as f:
        for row in rep["metrics"]:
            x = f["metrics"][row["metric"]][()]
            assert row["with_value"] == 40
            assert [row["p50"], row["p90"], row["p99"]] == list(np.percentile(x, [50, 90, 99]))
            assert row["max"] == np.max(x)
        worst = rep["worst"]
        x = f["metrics"][worst["metric"]][()]
        assert [w["run"] for w in worst["runs"]] == list(np.argsort(-x)[:5])
        assert worst["runs"][0]["parameters"]["structure.mass"] == f["parameters/structure.mass"][np.argmax(x)]


def test_the_text_report_lists_percentiles_worst_runs_and_how_to_rerun_one(swept):
    _, _, out = swept
    r = run("sweep-report", out, "--worst", "2")
    assert r.exit_code == 0, r.stderr
    assert "40 runs (monte-carlo, seed 5): 40 done, 0 failed, 0 pending" in r.stdout
    assert "p50" in r.stdout and "p99" in r.stdout and "manoeuvre.peak_rate" in r.stdout
    assert "worst runs by manoeuvre.rotation_angle (larger is worse):" in r.stdout
    assert "(9 more: --json)" in r.stdout           # 17 parameters, 8 shown
    assert f"rerun one: fe2flex sweep-report {out} --rerun" in r.stdout


def test_a_worst_run_reruns_with_simulate_to_the_same_figures(swept, tmp_path):
    _, _, out = swept
    rep = json.loads(run("sweep-report", out, "--json").stdout)
    k = rep["worst"]["runs"][0]["run"]
    r = run("sweep-report", out, "--rerun", k, "-o", tmp_path, "-q")
    assert r.exit_code == 0, r.stderr
    sim = run("simulate", tmp_path / f"run-{k}.h5", "--scenario", tmp_path / f"run-{k}.toml", "--json")
    assert sim.exit_code == 0, sim.stderr
    again = json.loads(sim.stdout)
    with h5py.File(out, "r") as f:
        for name in ("manoeuvre.rotation_angle", "manoeuvre.peak_rate", "checks.energy.drift"):
            group, key = name.rsplit(".", 1)
            sub = again[group] if group != "checks.energy" else next(c for c in again["checks"] if c["name"] == "energy")
            assert sub[key] == f["metrics"][name][k], name      # bit for bit


def test_plots_are_png_pictures_of_the_right_size(swept, tmp_path):
    import matplotlib.image as mpimg
    _, _, out = swept
    r = run("sweep-report", out, "--plots", tmp_path, "-q")
    assert r.exit_code == 0, r.stderr
    hist = mpimg.imread(tmp_path / "histograms.png")
    scat = mpimg.imread(tmp_path / "scatter.png")
    # 7 metrics on a 3-column grid (3 rows), 17 parameters (6 rows), 100 dpi, 4.2 x 3.2 in per panel
    assert hist.shape[:2] == (3 * 320, 3 * 420) and scat.shape[:2] == (6 * 320, 3 * 420)
    assert hist.std() > 0.05 and scat.std() > 0.05          # not blank


def test_the_same_command_on_a_finished_sweep_computes_nothing(swept):
    _, spec, out = swept
    r = run("sweep", spec, "--workers", "0", "-o", out, "--json")
    assert r.exit_code == 0, r.stderr
    o = json.loads(r.stdout)
    assert (o["computed"], o["already"], o["session"]) == (0, 40, 2)


def test_a_results_file_of_another_sweep_is_refused_unless_restarted(swept, tmp_path):
    d, _, out = swept
    other = write_spec(tmp_path, SMALL, runs=4, seed=6)
    before = out.read_bytes()
    assert_one_line_error(run("sweep", other, "--workers", "0", "-o", out), f"{out}: holds another sweep's results",
                          "--restart")
    assert out.read_bytes() == before
    fresh = tmp_path / "copy.h5"
    fresh.write_bytes(before)
    r = run("sweep", other, "--workers", "0", "-o", fresh, "--restart", "--json")
    assert r.exit_code == 0 and json.loads(r.stdout)["computed"] == 4


def _bad(tmp_path, body, **kw):
    spec = write_spec(tmp_path, body, **kw)
    return spec, run("sweep", spec, "--workers", "0", "-o", tmp_path / "r.h5")


@pytest.mark.parametrize("body, fragments", [
    ('[[dispersion]]\nparameter = "modes.frequncy"\ndistribution = "normal"\nmean = 1.0\nsigma = 0.1\n',
     ["[[dispersion]] #1 .parameter: modes.frequncy: unknown parameter (the modes group has frequency, damping_ratio)"]),
    ('[[dispersion]]\nparameter = "structure.mass"\ndistribution = "normal"\nmean = 1.0\nsigma = -0.1\n',
     ["[[dispersion]] #1 .sigma: -0.1 must be greater than 0"]),
    ('[[dispersion]]\nparameter = "modes.frequency[4]"\ndistribution = "uniform"\nlow = 0.9\nhigh = 1.1\n',
     ["modes.frequency[4]", "index 4 out of range 0..3 (the model has N = 4 modes)"]),
    ('[[dispersion]]\nparameter = "controller.bandwidth"\ndistribution = "uniform"\nlow = 0.9\nhigh = 1.1\n',
     ["controller.bandwidth: the scenario has no [controller] table"]),
    ('[[dispersion]]\nparameter = "structure.mass"\ndistribution = "uniform"\nlow = 0.9\nhigh = 1.1\nmean = 1.0\n',
     ["[[dispersion]] #1 .mean: not used by a uniform distribution (it takes low, high)"]),
    ('[[dispersion]]\nparameter = "structure.mass"\ndistribution = "uniform"\nlow = 0.9\nhigh = 1.1\n'
     '[[dispersion]]\nparameter = "structure.mass"\ndistribution = "normal"\nmean = 1.0\nsigma = 0.1\n',
     ["[[dispersion]] #2 .parameter: structure.mass is already dispersed by [[dispersion]] #1"]),
    ('[output]\nmetrics = ["control.settling_time"]\n', ["control.settling_time", "has no [controller] table"]),
    ('[output]\nmetrics = ["peak_rate"]\n', ["[output].metrics[0]: 'peak_rate' is not a metric"]),
    ('[output]\nhistory_step = 0.03\n', ["[output].history_step: 0.03 s is not a whole multiple",
                                          "output_step = 0.02 s"]),
    ('[sweep]\nruns = 3\n', ["not valid TOML"]),
])
def test_bad_specs_are_refused_in_one_line_before_any_run(body, fragments, tmp_path):
    spec, r = _bad(tmp_path, body)
    assert_one_line_error(r, f"{spec}: ", *fragments)
    assert not (tmp_path / "r.h5").exists()


def test_a_dispersion_that_makes_the_inertia_non_physical_is_refused_before_any_run(tmp_path):
    # Di Gennaro's J about its centre of mass: principal moments near 350, 270, 190 kg m^2;
    # J_xx three times over is beyond J_yy + J_zz: no mass distribution has it
    body = '[[dispersion]]\nparameter = "structure.inertia[0]"\ndistribution = "uniform"\nlow = 0.5\nhigh = 3.0\n'
    spec, r = _bad(tmp_path, body, runs=50)
    assert_one_line_error(r, f"{spec}: run ", "structure.inertia[0] = ", "the dispersed model is not physical",
                          "violate the triangle inequality")
    assert not (tmp_path / "r.h5").exists()


def test_a_density_that_goes_negative_is_refused_before_any_run(tmp_path):
    body = '[[dispersion]]\nparameter = "structure.mass"\ndistribution = "normal"\nmean = 1.0\nsigma = 1.0\n'
    spec, r = _bad(tmp_path, body, runs=50)
    assert_one_line_error(r, f"{spec}: run ", "the dispersed model is not physical")


def test_a_gain_the_scenario_parser_refuses_names_the_run_and_the_key(tmp_path):
    body = '[[dispersion]]\nparameter = "controller.bandwidth"\ndistribution = "normal"\nmean = 0.05\nsigma = 0.05\n'
    spec, r = _bad(tmp_path, body, scenario=CLOSED_LOOP, runs=50)
    assert_one_line_error(r, f"{spec}: run ", "controller.bandwidth = -", "[controller].bandwidth: ",
                          "must be greater than 0")


def test_grid_sampling_runs_every_combination_first_parameter_slowest(tmp_path):
    body = ('[[dispersion]]\nparameter = "structure.mass"\ndistribution = "grid"\nlow = 0.9\nhigh = 1.1\ncount = 3\n'
            '[[dispersion]]\nparameter = "initial.omega[2]"\ndistribution = "list"\nvalues = [0.0, 0.01]\n')
    spec = write_spec(tmp_path, body, runs=None, sampling="grid")
    r = run("sweep", spec, "--workers", "0", "-o", tmp_path / "r.h5", "-q")
    assert r.exit_code == 0, r.stderr
    with h5py.File(tmp_path / "r.h5", "r") as f:
        assert list(f["parameters/structure.mass"][()]) == [0.9, 0.9, 1.0, 1.0, 1.1, 1.1]
        assert list(f["parameters/initial.omega[2]"][()]) == [0.0, 0.01] * 3
    spec = write_spec(tmp_path, body, runs=5, sampling="grid")
    assert_one_line_error(run("sweep", spec, "--workers", "0", "-o", tmp_path / "s.h5"),
                          "[sweep].runs: 5, but the grid has 6 combinations")


def test_the_output_may_not_be_an_input(swept):
    d, spec, _ = swept
    assert_one_line_error(run("sweep", spec, "--workers", "0", "-o", d / "scenario.toml"),
                          "--output", "is an input ([sweep].scenario")


def test_a_run_that_diverges_is_a_failed_run_with_its_reason_not_a_failed_sweep(tmp_path):
    # 2000 rad/s about x: the centrifugal load throws the modes out past the radius of gyration
    # within a tenth of a second, and the compiled loop stops that run (compiled.Limits)
    body = '[[dispersion]]\nparameter = "initial.omega[0]"\ndistribution = "list"\nvalues = [0.01, 2000.0]\n'
    spec = write_spec(tmp_path, body, runs=None, sampling="grid")
    r = run("sweep", spec, "--workers", "0", "-o", tmp_path / "r.h5", "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["failed"] == 1
    with h5py.File(tmp_path / "r.h5", "r") as f:
        assert list(f["runs/status"][()]) == [1, 2]
        assert f["runs/message"][1].startswith(b"diverging at t = ") and f["runs/message"][0] == b""
        assert np.isnan(f["metrics/manoeuvre.peak_rate"][1]) and np.isfinite(f["metrics/manoeuvre.peak_rate"][0])
    rep = run("sweep-report", tmp_path / "r.h5")
    assert "2 runs (grid, seed 5): 1 done, 1 failed, 0 pending" in rep.stdout
    assert "failed: run 1: " in rep.stdout
    data = json.loads(run("sweep-report", tmp_path / "r.h5", "--json").stdout)
    assert all(m["done"] == 1 and m["with_value"] == 1 for m in data["metrics"])
