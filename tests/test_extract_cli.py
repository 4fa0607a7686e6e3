"""`fe2flex extract` on the shipped CalculiX samples: exit codes, output file, errors."""
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import fe2flex
from fe2flex.cli.exit_codes import EXIT_ERROR
from fe2flex.cli.main import cli

from cli_helpers import assert_one_line_error, run

SAMPLES = Path(__file__).resolve().parent.parent / "sample_meshes" / "calculix"


def test_extract_writes_a_model_that_loads_and_prints_the_summary(tmp_path):
    out = tmp_path / "bus.h5"
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "bus.frd"), "-o", str(out),
                                 "--modes", "7-12", "--damping-ratio", "0.01"])
    assert r.exit_code == 0, r.output
    removed = [line for line in r.stdout.splitlines() if line.startswith("rigid-body modes removed: ")]
    assert len(removed) == 1 and removed[0].count("(fit") == 6 and "EMAS STRUCT mass" in r.stdout   # free-free: 6
    m = fe2flex.load(out)
    assert m.n_modes == 6 and np.allclose(m.damping_ratio, 0.01)


def test_density_override_scales_the_mass(tmp_path):
    out = tmp_path / "b.h5"
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "beam_hex20r_double.frd"), "-o", str(out),
                                 "--density", "BEAM=3925", "--quiet", "--no-surface"])
    assert r.exit_code == 0, r.output
    assert abs(fe2flex.load(out).mass - 39.25) < 1e-9  # 0.01 m^3 of 3925 kg/m^3


@pytest.mark.parametrize("args,message", [
    (["--damping-ratio", "0.01,0.02"], "--damping-ratio: 2 values for 12 kept modes"),
    (["--modes", "40"], "mode 40 is not in"),
    (["--density", "nosuchset=1"], "--density: no element set 'nosuchset' in "),
    (["--density", "nosuchset=1"], "beam_hex20r.inp (any case; its sets: BEAM)"),
    (["--origin", "1,2"], "--origin"),
    (["--max-frequency", "-1"], "--max-frequency: -1.0 Hz, expected > 0"),
    (["--damping-ratio", "-0.1"], "--damping-ratio: [-0.1]: expected finite values >= 0"),
])
def test_bad_options_exit_non_zero_with_one_line_and_no_file(tmp_path, args, message):
    out = tmp_path / "m.h5"
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "beam_hex20r.frd"), "-o", str(out)] + args)
    assert r.exit_code == EXIT_ERROR
    assert message in r.output and len(r.output.strip().splitlines()) == 1
    assert not out.exists()


def test_missing_density_exits_non_zero_and_writes_nothing(tmp_path):
    d = tmp_path / "c"
    d.mkdir()
    (d / "panel_s8r.inp").write_text((SAMPLES / "panel_s8r.inp").read_text().replace("*DENSITY\n2.7e-9\n", ""))
    (d / "panel_s8r.frd").write_bytes((SAMPLES / "panel_s8r.frd").read_bytes())
    r = CliRunner().invoke(cli, ["extract", str(d / "panel_s8r.frd"), "--units", "mm-t-s"])
    assert r.exit_code == EXIT_ERROR and "no density for element set PANEL" in r.output
    assert not (d / "panel_s8r.h5").exists()


MESHIO = SAMPLES.parent / "meshio"


def test_the_default_output_on_an_input_says_it_is_the_default(tmp_path):
    # beam.xdmf's heavy data is beam.h5, which is also extract's default output
    for name in ("beam.xdmf", "beam.h5"):
        (tmp_path / name).write_bytes((MESHIO / name).read_bytes())
    r = run("extract", tmp_path / "beam.xdmf")
    assert_one_line_error(r, f"the default -o (INPUT with the suffix .h5) {tmp_path / 'beam.h5'}: is an input "
                             f"(read with INPUT {tmp_path / 'beam.xdmf'})")
    assert (tmp_path / "beam.h5").read_bytes() == (MESHIO / "beam.h5").read_bytes()


def test_set_names_reach_a_gmsh_file_as_typed(tmp_path):
    # Gmsh physical names keep their case: --density bus=250 is the set 'bus' (the
    # option once upper-cased every name, so a lower-case Gmsh set could not be named)
    text = (MESHIO / "bus.msh").read_bytes()
    for name in ("BUS", "PANEL_TOP", "PANEL_BOT", "BOOM"):
        text = text.replace(f'"{name}"'.encode(), f'"{name.lower()}"'.encode())
    (tmp_path / "lower.msh").write_bytes(text)
    args = ["--density", "bus=250", "--density", "panel_top=1784", "--density", "panel_bot=1784",
            "--thickness", "0.01", "--area", "0.0016", "-q"]
    r = run("extract", tmp_path / "lower.msh", *args, "--density", "boom=2700", "-o", tmp_path / "l.h5")
    assert r.exit_code == 0, r.stderr
    upper = (MESHIO / "bus.msh").parent
    r = run("extract", upper / "bus.msh", *[a.upper() if "=" in a else a for a in args],
            "--density", "BOOM=2700", "-o", tmp_path / "u.h5")
    assert r.exit_code == 0, r.stderr
    # the same sets got the same densities: the same mass, to the round-off of the
    # threads' summation order (the workers take chunks as they come free)
    assert fe2flex.load(tmp_path / "l.h5").mass == pytest.approx(fe2flex.load(tmp_path / "u.h5").mass, rel=1e-14)
    assert_one_line_error(run("extract", tmp_path / "lower.msh", *args, "--density", "BOOM=2700",
                              "-o", tmp_path / "x.h5"),
                          "--density: no element set named 'BOOM' in", "'boom'")
    assert not (tmp_path / "x.h5").exists()


def test_mode_fields_and_frequencies_reach_the_meshio_reader(tmp_path):
    out = tmp_path / "m.h5"
    # bus.vtu holds mode_1..mode_18 of bus.frd; pick two flexible ones and give them new frequencies
    r = CliRunner().invoke(cli, ["extract", str(MESHIO / "bus.vtu"), "-o", str(out), "--quiet",
                                 "--mode-field", "mode_8", "--mode-field", "mode_7", "--frequencies", "1.5,2.5"])
    assert r.exit_code == 0, r.output
    m = fe2flex.load(out)
    assert m.n_modes == 2 and np.allclose(m.frequency, [1.5, 2.5])
    from fe2flex.extraction import extract
    want = extract(SAMPLES / "bus.frd", modes="7-8")[0]
    assert np.allclose(np.abs(m.L), np.abs(want.L[::-1]), atol=1e-9 * np.sqrt(want.mass))


def test_one_glob_selects_the_modes_in_number_order(tmp_path):
    out = tmp_path / "g.h5"
    r = CliRunner().invoke(cli, ["extract", str(MESHIO / "bus.vtu"), "-o", str(out), "--quiet",
                                 "--mode-field", "mode_1?"])
    assert r.exit_code == 0, r.output
    assert fe2flex.load(out).n_modes == 9                # mode_10 .. mode_18, all flexible


def test_meshio_options_on_a_frd_exit_non_zero_with_one_line(tmp_path):
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "beam_hex20r.frd"), "-o", str(tmp_path / "x.h5"),
                                 "--frequencies", "1,2"])
    assert r.exit_code == EXIT_ERROR and "--frequencies: not an option for" in r.output
    assert len(r.output.strip().splitlines()) == 1


def test_an_mm_t_s_deck_read_as_si_is_warned_about(tmp_path):
    # panel_s8r is in mm-t-s: read as SI its 1.296 kg become 1.3e-3 kg spread over a
    # 600 m x 400 m box, a bulk density of about 1e-8 kg/m^3 no structure has
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "panel_s8r.frd"), "-o", str(tmp_path / "p.h5")])
    assert r.exit_code == 0, r.output
    assert "looks implausible for SI input" in r.output and "--units mm-t-s" in r.output
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "panel_s8r.frd"), "-o", str(tmp_path / "p.h5"),
                                 "--units", "mm-t-s"])
    assert r.exit_code == 0 and "implausible" not in r.output


def test_extract_of_the_expanded_hub_clamped_bus_says_its_route_and_keeps_a_surface(tmp_path):
    out = tmp_path / "hub.h5"
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "bus_hub_clamped_expanded.frd"), "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "expanded route" in r.output
    m = fe2flex.load(out)
    # the surface for pictures: the expanded solids' outer faces, panels included
    assert m.surface is not None and m.surface.points[:, 1].max() > 2.4


def test_warnings_go_to_stderr_and_the_summary_to_stdout(tmp_path):
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "panel_s8r.frd"), "-o", str(tmp_path / "p.h5")])
    assert r.exit_code == 0, r.output
    warned = [line for line in r.stderr.splitlines() if line.startswith("warning: ")]
    assert any("looks implausible for SI input" in w for w in warned)
    assert not any(line.startswith("warning") for line in r.stdout.splitlines()) and "mass" in r.stdout and r.stdout.rstrip().endswith(f"wrote {tmp_path / 'p.h5'}")


def test_extract_q_prints_nothing_on_stdout_but_keeps_the_warnings(tmp_path):
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "panel_s8r.frd"), "-o", str(tmp_path / "p.h5"), "-q"])
    assert r.exit_code == 0 and r.stdout == ""
    assert "looks implausible for SI input" in r.stderr
    assert (tmp_path / "p.h5").exists()


def test_extract_json_is_the_report_with_the_model_summary(tmp_path):
    import json
    out = tmp_path / "b.h5"
    r = CliRunner().invoke(cli, ["extract", str(SAMPLES / "bus.frd"), "-o", str(out), "--modes", "7-12", "--json"])
    assert r.exit_code == 0, r.output
    rep = json.loads(r.stdout)
    m = fe2flex.load(out)
    assert rep["output"] == str(out) and rep["kept_modes"] == list(range(7, 13))
    assert rep["model"]["n_modes"] == m.n_modes == 6 and rep["model"]["mass_kg"] == m.mass
    assert [row[0] for row in rep["rigid_modes"]] == [1, 2, 3, 4, 5, 6]     # free-free: six rigid-body modes
    assert rep["crosscheck"] and all({"fe2flex", "solver", "relative_difference", "tolerance"} <= set(v)
                                     for v in rep["crosscheck"].values())
