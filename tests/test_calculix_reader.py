"""The CalculiX reader on the shipped samples (sample_meshes/calculix, made by ccx 2.20)."""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fe2flex.errors import ParameterError, ReadError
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


BAD_EDITS = [
    (lambda i, f: (i.replace("*DENSITY\n7850.\n", ""), f), "no density for element set BEAM"),
    (lambda i, f: (i, f[: len(f) // 2]), "truncated .frd"),
    (lambda i, f: (i, f.replace(b"  DISP  ", b"  STRESS")), "no modes found"),
    (lambda i, f: (i, f.replace(b" -1         5 ", b" -1         5        nan", 1)), "node 5"),
    (lambda i, f: (i.replace("TYPE=C3D20R", "TYPE=C3D27Q"), f), "unknown element type 'C3D27Q'"),
    (lambda i, f: (i.replace("TYPE=C3D20R", "TYPE=C3D8I"), f), "internal"),
]
BAD_IDS = ["no-density", "truncated", "no-modes", "nan", "unknown-type", "c3d8i"]


@pytest.mark.parametrize("edit,message", BAD_EDITS, ids=BAD_IDS)
def test_bad_input_is_one_line_naming_what_and_where(tmp_path, edit, message):
    path = _break(tmp_path, "beam_hex20r", edit)
    with pytest.raises(ReadError) as e:
        read(path)
    assert message in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize("edit,message", BAD_EDITS, ids=BAD_IDS)
def test_bad_input_at_the_command_line_exits_1_with_one_line_and_no_file(tmp_path, edit, message):
    from cli_helpers import assert_one_line_error, run
    path = _break(tmp_path, "beam_hex20r", edit)
    out = tmp_path / "out.h5"
    assert_one_line_error(run("extract", path, "-o", out), message)
    assert not out.exists() and not any(p.name.startswith(".out.h5") for p in tmp_path.iterdir())


@pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX ccx is not installed")
def test_reader_reads_what_ccx_writes_now(tmp_path):
    for f in ("panel_s8r.inp",):
        (tmp_path / f).write_text((SAMPLES / f).read_text())
    subprocess.run(["ccx", "-i", "panel_s8r"], cwd=tmp_path, check=True, capture_output=True)
    fresh, shipped = read(tmp_path / "panel_s8r.frd"), read(SAMPLES / "panel_s8r.frd")
    np.testing.assert_allclose(fresh.frequency, shipped.frequency, rtol=1e-6)
    assert fresh.shapes.shape == shipped.shapes.shape


# -- inverted element, short DISP block, sets and sections -----------------------------
_DECK_E1 = "1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15,\n16, 17, 18, 19, 20"
#: element 1 mirrored (bottom and top faces swapped): det J < 0 everywhere
_MIRRORED = [5, 6, 7, 8, 1, 2, 3, 4, 13, 14, 15, 16, 9, 10, 11, 12, 17, 18, 19, 20]


def _frd_nodes(ids):  # an ASCII .frd element's two -2 records (format 1: 10-digit ids)
    return b"\n".join(b" -2" + b"".join(b"%10d" % n for n in ids[k:k + 10]) for k in (0, 10))


def _mirror_element_1(inp, frd):
    inp = inp.replace(_DECK_E1, "1, " + ", ".join(map(str, _MIRRORED[:15])) + ",\n"
                      + ", ".join(map(str, _MIRRORED[15:])))
    frd_order = _MIRRORED[:12] + _MIRRORED[16:] + _MIRRORED[12:16]    # FRD_TO_VTK["hex20"]
    old = _frd_nodes(list(range(1, 13)) + [17, 18, 19, 20, 13, 14, 15, 16])
    assert old in frd or not frd
    return inp, frd.replace(old, _frd_nodes(frd_order), 1)


def test_inverted_element_is_named(tmp_path):
    from fe2flex.extraction import extract
    path = _break(tmp_path, "beam_hex20r", _mirror_element_1)
    with pytest.raises(ReadError) as e:
        extract(path)
    assert str(e.value).startswith("element 1 (hex20): inverted (det J = -") and "\n" not in str(e.value)


def _drop_last_disp_record(inp, frd):
    if not frd:
        return inp, frd
    lines = frd.split(b"\n")
    head = next(i for i, ln in enumerate(lines) if ln.startswith(b"  100CL"))
    end = next(i for i in range(head, len(lines)) if lines[i].startswith(b" -3"))
    n = int(lines[head][24:].split()[0])
    lines[head] = lines[head].replace(b" %d " % n, b" %d " % (n - 1), 1)
    del lines[end - 1]
    return inp, b"\n".join(lines)


def test_disp_block_shorter_than_the_mesh_names_the_mode_and_both_counts(tmp_path):
    path = _break(tmp_path, "beam_hex20r", _drop_last_disp_record)
    with pytest.raises(ReadError) as e:
        read(path)
    n = len(read(SAMPLES / "beam_hex20r.frd").points)
    assert f"mode 1: the DISP block has {n - 1} nodes, the mesh {n}" in str(e.value)


def test_nset_generate_lists_first_to_last_by_step(tmp_path):
    from fe2flex.readers.calculix_inp import read_deck
    deck = ("*NODE\n" + "".join(f"{i}, {i}., 0., 0.\n" for i in range(1, 11))
            + "*ELEMENT, TYPE=B31, ELSET=B\n1, 1, 2\n*NSET, NSET=ODD, GENERATE\n1, 9, 2\n"
            "*NSET, NSET=ALLN, GENERATE\n1, 10\n*BOUNDARY\nODD, 1, 3\n")
    (tmp_path / "d.inp").write_text(deck)
    d = read_deck(tmp_path / "d.inp")
    assert d.nsets["ODD"] == [1, 3, 5, 7, 9] and d.nsets["ALLN"] == list(range(1, 11))
    assert sorted(d.boundary) == [1, 3, 5, 7, 9] and d.boundary[5] == {1, 2, 3}


_BEAM_DECK = """*NODE
1, 0, 0, 0
2, 0.25, 0, 0
3, 0.5, 0, 0
4, 0.75, 0, 0
5, 1.0, 0, 0
*ELEMENT, TYPE=B32R, ELSET=BOOM
1, 1, 2, 3
2, 3, 4, 5
*MATERIAL, NAME=AL
*ELASTIC
70e9, 0.33
*DENSITY
2700.
*BEAM SECTION, ELSET=BOOM, MATERIAL=AL, SECTION={section}
{dims}
0., 0., 1.
*BOUNDARY
1, 1, 6
*STEP
*FREQUENCY
2
*NODE FILE, OUTPUT=2D
U
*EL PRINT, ELSET=BOOM, TOTALS=ONLY
EMAS
*END STEP
"""


@pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX ccx is not installed")
@pytest.mark.parametrize("section,dims,area,ccx_rtol", [
    # BOX a, b, t1..t4: a b - (a - t1 - t3)(b - t2 - t4); ccx's beamintscheme is exact for it
    ("BOX", (0.1, 0.05, 0.01, 0.002, 0.004, 0.006), 0.1 * 0.05 - 0.086 * 0.042, 1e-6),
    # CIRC d1, d2: pi d1 d2 / 4; ccx's 50-point rule integrates 1.2 % less (measured)
    ("CIRC", (0.02, 0.01), np.pi * 0.02 * 0.01 / 4, 1.5e-2),
])
def test_beam_section_area_is_the_section_ccx_integrates(tmp_path, section, dims, area, ccx_rtol):
    from fe2flex.extraction import extract
    (tmp_path / "b.inp").write_text(_BEAM_DECK.format(section=section, dims=", ".join(map(str, dims))))
    subprocess.run(["ccx", "-i", "b"], cwd=tmp_path, check=True, capture_output=True)
    m, r = extract(tmp_path / "b.frd", origin="fe")
    assert abs(m.mass - 2700 * area * 1.0) < 1e-12 * m.mass
    emas = r.ccx_convention["emas"]["BOOM"]["ref_mass"]
    assert abs(m.mass - emas) <= ccx_rtol * emas


def test_c3d15_wedges_read_with_positive_volume_and_ccx_mass():
    # plate_c3d15: wedges written as ccx wants them (it rejects a non-positive
    # Jacobian), bottom triangle counter-clockwise seen from the top one, as in
    # fe2flex's (VTK) wedge15: the det J check passes and the volume is the plate's
    from fe2flex.extraction import extract
    fe = read(SAMPLES / "plate_c3d15.frd")
    assert [b.kind for b in fe.blocks] == ["wedge15"]
    m, r = extract(SAMPLES / "plate_c3d15.frd", origin="fe")
    assert abs(m.mass - 7850 * 0.6 * 0.4 * 0.02) < 1e-9 * m.mass
    # ccx's 9-point C3D15 mass rule (3 in-plane x 3 through) normalises its modes
    c = r.ccx_convention
    assert np.abs(c["modal_mass"] - np.eye(len(c["modal_mass"]))).max() < 2e-5


def _frd_alone(tmp_path, job):
    (tmp_path / f"{job}.frd").write_bytes((SAMPLES / f"{job}.frd").read_bytes())
    return tmp_path / f"{job}.frd"


def test_frd_without_deck_needs_deck_or_one_density(tmp_path):
    with pytest.raises(ReadError) as e:
        read(_frd_alone(tmp_path, "beam_hex20r_double"))
    assert "give the .inp with deck= / --deck" in str(e.value) and "(density= / --density)" in str(e.value)


def test_a_set_the_deck_lacks_is_a_parameter_error_naming_it_as_typed():
    # the library's keyword (the CLI writes it as its flag) and the name as given:
    # ccx's set names ignore case, so 'beam' is the deck's BEAM and 'nope' is no set
    assert read(SAMPLES / "beam_hex20r_double.frd", density={"beam": 3925.0}).blocks
    with pytest.raises(ParameterError) as e:
        read(SAMPLES / "beam_hex20r_double.frd", density={"beam": 3925.0, "nope": 1.0})
    assert e.value.parameter == "density"
    assert str(e.value).startswith("density: no element set 'nope' in ") and "its sets: BEAM" in str(e.value)


def test_frd_without_deck_uses_its_own_elements_with_a_warning(tmp_path):
    from fe2flex.extraction import extract
    m, r = extract(_frd_alone(tmp_path, "beam_hex20r_double"), density=7850.0, origin="fe")
    assert abs(m.mass - 78.5) < 1e-9 * 78.5          # 1.0 x 0.1 x 0.1 m of 7850 kg/m^3 (the deck's)
    assert np.allclose(m.centre_of_mass, [0.5, 0.05, 0.05], atol=1e-12)
    assert any("no deck" in w and "C3D20 vs C3D20R" in w for w in r.warnings)
    with_deck, _ = extract(SAMPLES / "beam_hex20r_double.frd", origin="fe")
    np.testing.assert_allclose(m.L, with_deck.L, atol=1e-9 * np.abs(with_deck.L).max())


# -- ccx's default (expanded 3-D) output of shells and beams ---------------------------
from fe2flex.readers.calculix import read_calculix  # noqa: E402

def test_expanded_output_is_read_as_the_deck_elements_solids():
    fe = read_calculix(SAMPLES / "bus_expanded.frd")
    assert fe.solver.route == "expanded"
    kinds = {b.kind: b for b in fe.blocks}
    # 8 core C3D20 + 20 S8R + 5 B32R expanded into 33 hex20; 3 point masses
    assert len(kinds["hex20"].ids) == 33 and len(kinds["vertex"].ids) == 3
    hx = kinds["hex20"]
    panel = np.isin(hx.sets, ["PANEL_TOP", "PANEL_BOT"])
    # solid densities (kg/m^3), not rho*t: the 10 mm thickness is in the geometry
    assert np.all(hx.density[panel] == 1784.0) and np.all(hx.density[hx.sets == "BOOM"] == 2700.0)
    assert fe.solver.element_types[9] == "C3D20R" and fe.solver.element_types[1] == "C3D20"
    # the tip mass's node (2.0, 0, 0.6) is not in the .frd (expanded): one extra point there
    tip = fe.points[kinds["vertex"].connectivity[-1, 0]]
    assert np.allclose(tip, [2.0, 0.0, 0.6])
    # five knots where the boom runs along the top panel's root line (make_samples.py)
    assert len(fe.solver.knots) == 5


def test_density_override_on_an_expanded_set_scales_its_mass():
    from fe2flex.invariants import integrate
    base = integrate(read_calculix(SAMPLES / "panel_s8r_expanded.frd")).mass
    half = integrate(read_calculix(SAMPLES / "panel_s8r_expanded.frd", density={"PANEL": 1.35e-9})).mass
    assert abs(base - 1.296e-3) < 1e-15 and abs(half - base / 2) < 1e-15   # t/mm^3: 600 x 400 x 2 mm


def test_expanded_shared_shell_node_takes_the_mpc_mean_not_the_frd_value():
    # at a panel node shared with the core the .frd writes (b + 4 m + t) / 6 of the
    # expanded nodes; ccx's MPC ties the node to (b + t) / 2, which the reader uses
    from fe2flex.readers.calculix_frd import read_frd
    frd = read_frd(SAMPLES / "bus_expanded.frd")
    fe = read_calculix(SAMPLES / "bus_expanded.frd")
    row = {int(n): i for i, n in enumerate(fe.solver.node_ids)}
    k = list(frd.modes[10].node_ids).index(1)          # deck node 1: core corner, top panel root
    # they differ by 1.1e-6 of the mode's largest displacement (enough for 1e-5 of modal mass)
    assert np.abs(frd.modes[10].disp[k] - fe.shapes[10, row[1]]).max() > 5e-7 * np.abs(fe.shapes[10]).max()
    col = np.flatnonzero(np.linalg.norm(fe.points - fe.points[row[1]], axis=1) < 0.0051)
    col = [c for c in col if c != row[1]]
    z = fe.points[col, 2]
    b, t = col[int(np.argmin(z))], col[int(np.argmax(z))]
    assert np.abs(fe.shapes[10, row[1]] - (fe.shapes[10, b] + fe.shapes[10, t]) / 2).max() < 1e-15


def test_s4_expanded_into_c3d8i_is_refused():
    # ccx expands S4 into C3D8I, whose incompatible modes the .frd does not hold
    from fe2flex.readers import calculix_expanded as cx
    from fe2flex.readers.calculix_inp import read_deck
    dk = read_deck(SAMPLES / "panel_s8r_expanded.inp")
    dk.elements = {e: ("S4", n[:4]) for e, (t, n) in dk.elements.items()}
    with pytest.raises(ReadError, match="C3D8I.*OUTPUT=2D"):
        cx.detect(dk, read_frd(SAMPLES / "panel_s8r_expanded.frd"), "p.frd")


def test_dat_cut_short_anywhere_is_read_whole_or_refused_naming_the_file(tmp_path):
    # the cross-check pairs the participation and effective-mass rows with the
    # eigenvalue table's by position: a table cut short must not be taken for one
    text = (SAMPLES / "bus_hub_clamped.dat").read_text()
    whole = read_dat(SAMPLES / "bus_hub_clamped.dat")
    cut = tmp_path / "cut.dat"
    rows = []                      # from each table's first row to the end of its last
    for title, first, last in (("P A R T I C I P A T I O N", "\n      1 ", "\n     12 "),
                               ("E F F E C T I V E   M O D A L", "\n      1 ", "\n     12 "),
                               ("T O T A L   E F F E C T I V E", "\n          0.", "\n          0.")):
        at = text.index(title)
        rows.append(range(text.index(first, at) + 1, text.index("\n", text.index(last, at) + 1)))
    for n in range(0, len(text), 23):
        cut.write_text(text[:n])
        try:
            dat = read_dat(cut)
        except ReadError as e:
            assert str(e).startswith(f"{cut}") and "\n" not in str(e), (n, str(e))
            continue
        assert not any(n in r for r in rows), n
        for table in (dat.participation, dat.effective_mass):
            if table is not None:
                assert table.shape == (len(dat.mode_numbers), 6), n
        if dat.total_effective_mass is not None:
            np.testing.assert_array_equal(dat.total_effective_mass, whole.total_effective_mass)


def test_dat_cut_in_its_participation_table_is_one_line_at_the_command_line(tmp_path):
    from cli_helpers import assert_one_line_error, run
    for suffix in ("frd", "inp"):
        shutil.copy(SAMPLES / f"bus_hub_clamped.{suffix}", tmp_path / f"bus.{suffix}")
    text = (SAMPLES / "bus_hub_clamped.dat").read_text()
    cut = text.index("\n", text.index("      7 ", text.index("P A R T I C I P A T I O N")))
    (tmp_path / "bus.dat").write_text(text[:cut + 1])
    out = tmp_path / "bus.h5"
    assert_one_line_error(run("extract", tmp_path / "bus.frd", "-o", out),
                          "the participation factors table lists modes 1-7, the eigenvalue table 1-12")
    assert not out.exists()
