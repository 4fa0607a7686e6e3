"""extract's figures against CalculiX's own (.dat of the shipped samples, ccx 2.20).

ccx prints 7 significant digits, so "equal" means within that print's rounding
(5e-7 relative) where fe2flex's integration is exact."""
from pathlib import Path

import numpy as np
import pytest

from fe2flex.extract import extract

SAMPLES = Path(__file__).resolve().parent.parent / "sample_meshes" / "calculix"
PRINT = 5e-7  # half a unit in the 7th digit


def _run(job, units="SI", **kw):
    return extract(SAMPLES / f"{job}.frd", units=units, origin="fe", **kw)


@pytest.mark.parametrize("job,units", [("beam_hex20r", "SI"), ("beam_hex20r_double", "SI"),
                                       ("panel_s8r", "mm-t-s"), ("block_tet10", "mm-t-s"), ("bus", "SI")])
def test_mass_and_centre_of_gravity_equal_ccx_emas(job, units):
    _, r = _run(job, units)
    (name, e), = r.ccx_convention["emas"].items()
    assert abs(e["mass"] - e["ref_mass"]) <= PRINT * e["ref_mass"]
    size = 1.0 if units == "SI" else 1e-3  # metres of the largest extent, for near-zero components
    assert np.abs(e["cog"] - e["ref_cog"]).max() <= PRINT * max(np.abs(e["ref_cog"]).max(), size)


@pytest.mark.parametrize("job,units,tol", [
    ("beam_hex20r_double", "SI", 1e-6),   # float64 mode shapes
    ("beam_hex20r", "SI", 2e-5),          # %12.5E mode shapes
    ("block_tet10", "mm-t-s", 2e-5)])
def test_participation_factors_in_ccx_convention_equal_ccx(job, units, tol):
    _, r = _run(job, units)
    c = r.ccx_convention
    for ours, ref in ((c["L"], c["ref_L"]), (c["S"], c["ref_S"])):
        # relative to the largest factor of the run (modes like torsion have none to speak of)
        assert np.abs(ours - ref).max() <= tol * np.abs(ref).max()


def test_whole_body_differs_from_ccx_convention_on_a_clamped_beam():
    # the point: ccx drops the constrained rows; about 1e-3 relative here
    m, r = _run("beam_hex20r_double")
    c = r.ccx_convention
    d = np.abs(m.L - c["ref_L"]).max() / np.abs(c["ref_L"]).max()
    assert 1e-4 < d < 1e-2


def test_free_free_bus_rigid_modes_removed_and_flexible_ones_carry_no_momentum():
    m, r = _run("bus")
    assert [n for n, _, _ in r.rigid_modes] == [1, 2, 3, 4, 5, 6]
    assert r.kept_modes == list(range(7, 19))
    # MODEL.md section 2: free-free flexible modes have L = 0 (and S = 0 about the c.o.m.)
    c = r.ccx_convention
    flex = np.isin(c["mode_numbers"], r.kept_modes)
    sqrtM = np.sqrt(m.mass)
    # fe2flex integrates shells on the mid-surface (rho t) and beams on the axis (rho A);
    # ccx expands both into C3D20R: the two masses differ by the through-thickness
    # terms, which leave the flexible modes about 1.4e-5 sqrt(M) of momentum here
    assert np.abs(m.L).max() < 3e-5 * sqrtM
    # whole body = ccx convention here (no constrained dofs): equal to ccx's, relative to sqrt(M)
    assert np.abs(c["L"][flex] - c["ref_L"][flex]).max() < 3e-5 * sqrtM


@pytest.mark.parametrize("job,units,tol", [("beam_hex20r_double", "SI", 5e-3), ("block_tet10", "mm-t-s", 2e-2),
                                           ("bus", "SI", 2e-2)])
def test_modal_mass_is_identity_to_within_ccx_mass_rule(job, units, tol):
    # ccx integrates the C3D20R and C3D10 mass with reduced rules and expands shells
    # and beams into C3D20R: its modes are mass-normalised in its mass, not fe2flex's exact one
    m, r = _run(job, units)
    assert r.modal_mass_deviation is not None and r.modal_mass_deviation < tol


def test_mm_t_s_panel_comes_out_in_si():
    m, r = _run("panel_s8r", "mm-t-s")
    assert abs(m.mass - 1.296) < 1e-12          # 600 x 400 x 2 mm of 2700 kg/m^3
    assert np.allclose(m.centre_of_mass, [0.8, 0.4, 0.3])
    assert np.allclose(np.diag(m.modal_mass), 1.0, atol=2e-2)


def test_origin_com_puts_the_centre_of_mass_at_zero_and_stores_it():
    m, _ = extract(SAMPLES / "bus.frd")
    assert np.abs(m.first_moment).max() < 1e-9 * m.mass
    assert m.origin[2] != 0.0 and m.surface is not None
