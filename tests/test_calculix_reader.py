"""The CalculiX reader on the shipped samples (sample_meshes/calculix, made by ccx 2.20)."""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fe2flex.errors import ReadError
from fe2flex.readers import read
from fe2flex.readers.calculix_dat import read_dat
from fe2flex.readers.calculix_frd import read_frd

SAMPLES = Path(__file__).resolve().parent.parent / "sample_meshes" / "calculix"


def test_ascii_and_double_frd_hold_the_same_modes_to_six_digits():
    a = read_frd(SAMPLES / "beam_hex20r.frd")
    b = read_frd(SAMPLES / "beam_hex20r_double.frd")
    assert not a.binary and b.binary and b.double
    assert np.array_equal(a.node_ids, b.node_ids) and a.elements == b.elements
    assert len(a.modes) == len(b.modes) == 12
    for x, y in zip(a.modes, b.modes):
        # %12.5E keeps 6 significant digits: half a unit of the 6th, relative to the mode's size
        assert np.abs(x.disp - y.disp).max() <= 5e-6 * np.abs(y.disp).max()


def test_frd_eigenvalues_match_the_dat_table():
    frd, dat = read_frd(SAMPLES / "bus.frd"), read_dat(SAMPLES / "bus.dat")
    ev = np.array([m.eigenvalue for m in frd.modes])
    assert np.array_equal([m.number for m in frd.modes], dat.mode_numbers)
    np.testing.assert_allclose(ev, dat.eigenvalue, rtol=1e-6, atol=1e-12)


def test_frd_hex20_order_puts_vertical_mid_edges_at_positions_13_to_16():
    fe = read(SAMPLES / "beam_hex20r.frd")
    (b,) = fe.blocks
    X = fe.points[b.connectivity[0]]
    # VTK hex20: nodes 16-19 (0-based) are the mid-height edge nodes of the cell
    z = X[:, 2]
    assert np.allclose(z[16:20], 0.5 * (z[:4] + z[4:8]))


@pytest.mark.parametrize("job,kinds,n_modes", [
    ("beam_hex20r", {"hex20"}, 12), ("panel_s8r", {"quad8"}, 12), ("block_tet10", {"tet10"}, 10),
    ("bus", {"hex20", "quad8", "line3", "vertex"}, 18)])
def test_reader_gives_the_deck_elements_and_all_modes(job, kinds, n_modes):
    fe = read(SAMPLES / f"{job}.frd")
    assert {b.kind for b in fe.blocks} == kinds
    assert fe.n_modes == n_modes and np.all(np.isfinite(fe.shapes))
    dat = read_dat(SAMPLES / f"{job}.dat")
    np.testing.assert_allclose(fe.frequency, dat.frequency, rtol=1e-6, atol=1e-9)


def _break(tmp_path, job, edit, name=None):
    d = tmp_path / "case"
    d.mkdir(exist_ok=True)
    inp = (SAMPLES / f"{job}.inp").read_text()
    frd = (SAMPLES / f"{job}.frd").read_bytes()
    for inc in SAMPLES.glob("*.inc"):
        (d / inc.name).write_text(edit(inc.read_text(), b"")[0])  # the mesh of beam_hex20r
    inp, frd = edit(inp, frd)
    (d / f"{name or job}.inp").write_text(inp)
    (d / f"{name or job}.frd").write_bytes(frd)
    return d / f"{name or job}.frd"


@pytest.mark.parametrize("edit,message", [
    (lambda i, f: (i.replace("*DENSITY\n7850.\n", ""), f), "no density for element set BEAM"),
    (lambda i, f: (i, f[: len(f) // 2]), "truncated .frd"),
    (lambda i, f: (i, f.replace(b"  DISP  ", b"  STRESS")), "no modes found"),
    (lambda i, f: (i, f.replace(b" -1         5 ", b" -1         5        nan", 1)), "node 5"),
    (lambda i, f: (i.replace("TYPE=C3D20R", "TYPE=C3D27Q"), f), "unknown element type 'C3D27Q'"),
    (lambda i, f: (i.replace("TYPE=C3D20R", "TYPE=C3D8I"), f), "internal"),
])
def test_bad_input_is_one_line_naming_what_and_where(tmp_path, edit, message):
    path = _break(tmp_path, "beam_hex20r", edit)
    with pytest.raises(ReadError) as e:
        read(path)
    assert message in str(e.value) and "\n" not in str(e.value)


@pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX ccx is not installed")
def test_reader_reads_what_ccx_writes_now(tmp_path):
    for f in ("panel_s8r.inp",):
        (tmp_path / f).write_text((SAMPLES / f).read_text())
    subprocess.run(["ccx", "-i", "panel_s8r"], cwd=tmp_path, check=True, capture_output=True)
    fresh, shipped = read(tmp_path / "panel_s8r.frd"), read(SAMPLES / "panel_s8r.frd")
    np.testing.assert_allclose(fresh.frequency, shipped.frequency, rtol=1e-6)
    assert fresh.shapes.shape == shipped.shapes.shape
