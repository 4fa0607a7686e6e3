"""No command writes over one of its inputs, nor two outputs on one path; a
write the OS refuses is one line naming the final path and the reason."""
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import assert_one_line_error, read_only_dir, run
from model_factory import point_cloud_model

ROOT = Path(__file__).resolve().parents[1]
CALCULIX = ROOT / "sample_meshes" / "calculix"
MESHIO = ROOT / "sample_meshes" / "meshio"
WHEELS = ROOT / "sample_meshes" / "wheels" / "vscmg_pyramid.toml"
SCENARIO = "[simulation]\nduration = 0.2\noutput_step = 0.1\n"


def _copy(tmp_path, *names, src=CALCULIX):
    for n in names:
        shutil.copy(src / n, tmp_path / n)
    return [tmp_path / n for n in names]


def _snapshot(d: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.is_file()}


def _refused(tmp_path, *args, fragments=("is an input",)):
    before = _snapshot(tmp_path)
    r = run(*args)
    assert_one_line_error(r, *fragments)
    assert _snapshot(tmp_path) == before      # nothing written, nothing changed
    return r


@pytest.fixture
def beam(tmp_path):
    return _copy(tmp_path, "beam_hex20r.frd", "beam_hex20r.inp", "beam_hex20r_mesh.inc", "beam_hex20r.dat")


@pytest.mark.parametrize("target", ["beam_hex20r.frd", "beam_hex20r.inp", "beam_hex20r_mesh.inc",
                                    "beam_hex20r.dat"])
def test_extract_refuses_to_write_over_the_frd_its_deck_includes_or_dat(beam, tmp_path, target):
    r = _refused(tmp_path, "extract", beam[0], "-o", tmp_path / target)
    assert target in r.stderr


def test_extract_refuses_a_deck_given_with_deck_as_output(beam, tmp_path):
    deck = tmp_path / "other.inp"
    shutil.copy(beam[1], deck)
    _refused(tmp_path, "extract", beam[0], "--deck", deck, "-o", deck, fragments=("is an input (--deck)",))


def test_extract_of_an_xdmf_does_not_replace_its_hdf5_heavy_data(tmp_path):
    # beam.xdmf keeps its arrays in beam.h5: the default output, INPUT.h5, is that file
    xdmf, heavy = _copy(tmp_path, "beam.xdmf", "beam.h5", src=MESHIO)
    r = _refused(tmp_path, "extract", xdmf)
    assert "beam.h5" in r.stderr and "read with INPUT" in r.stderr


@pytest.mark.parametrize("link", ["symlink", "hardlink"])
def test_an_output_linked_to_an_input_is_refused(beam, tmp_path, link):
    out = tmp_path / "model.h5"
    (os.symlink if link == "symlink" else os.link)(beam[0], out)
    _refused(tmp_path, "extract", beam[0], "-o", out)


def test_an_output_named_through_another_path_to_the_input_is_refused(beam, tmp_path):
    sub = tmp_path / "sub"
    sub.mkdir()
    _refused(tmp_path, "extract", beam[0], "-o", sub / ".." / beam[0].name)


def test_build_refuses_to_write_over_its_spec(tmp_path):
    spec, = _copy(tmp_path, "di_gennaro.toml", src=ROOT / "sample_meshes")
    _refused(tmp_path, "build", spec, "-o", spec, fragments=("is an input (SPEC)",))


@pytest.fixture
def model(tmp_path):
    path = tmp_path / "m.h5"
    point_cloud_model(np.random.default_rng(5), N=2, K=2).save(path)
    (tmp_path / "s.toml").write_text(SCENARIO)
    return path


@pytest.mark.parametrize("flag", ["--states", "--rrd", "--report"])
@pytest.mark.parametrize("target", ["m.h5", "s.toml"])
def test_simulate_refuses_to_write_over_the_model_or_the_scenario(model, tmp_path, flag, target):
    r = _refused(tmp_path, "simulate", model, "-s", tmp_path / "s.toml", flag, tmp_path / target)
    assert flag in r.stderr


def test_simulate_refuses_two_outputs_on_one_path(model, tmp_path):
    o = tmp_path / "o"
    _refused(tmp_path, "simulate", model, "-s", tmp_path / "s.toml", "--states", o, "--rrd", o, "--report", o,
             fragments=("--states and --rrd are the same file",))


def test_mount_wheels_rewrites_its_model_in_place_only_with_replace(model, tmp_path):
    _refused(tmp_path, "mount-wheels", model, WHEELS, "-o", model, fragments=("give --replace",))
    r = run("mount-wheels", model, WHEELS, "-o", model, "--replace", "-q")
    assert r.exit_code == 0, r.stderr
    import fe2flex
    assert fe2flex.load(model).n_wheels == 4          # the pyramid replaced the model's two wheels
    wheels, = _copy(tmp_path, "vscmg_pyramid.toml", src=WHEELS.parent)
    _refused(tmp_path, "mount-wheels", model, wheels, "-o", wheels, "--replace",
             fragments=("is an input (WHEELS_FILE)",))


# -- the OS refuses the write: the final name and the reason, never the temporary name

@pytest.mark.parametrize("what", ["build", "extract", "--states", "--rrd", "--report"])
def test_a_directory_the_os_refuses_is_one_line_naming_the_file_and_the_reason(what, model, tmp_path):
    d = read_only_dir(tmp_path)
    out = d / "out.file"
    if what == "build":
        r = run("build", ROOT / "sample_meshes" / "di_gennaro.toml", "-o", out)
    elif what == "extract":
        r = run("extract", CALCULIX / "beam_hex20r.frd", "-o", out)
    else:
        r = run("simulate", model, "-s", tmp_path / "s.toml", what, out, "-q")
    assert_one_line_error(r, f"{out}: cannot write: Permission denied")
    assert ".tmp" not in r.stderr and "::" not in r.stderr
