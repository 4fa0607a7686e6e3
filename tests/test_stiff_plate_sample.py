"""The stiff plate samples (sample_meshes/calculix/make_plate.py): ccx's own run of a
free and a hub-clamped C3D20 plate with 8 modes up to ~800 Hz, what the stiff
integrator and the Exudyn benchmark are measured on."""
from pathlib import Path

import numpy as np
import pytest

from fe2flex import extract

SAMPLES = Path(__file__).resolve().parent.parent / "sample_meshes" / "calculix"
#: the plate: 0.55 x 0.44 x 0.012 m of aluminium (2700 kg/m^3), centred on the origin
MASS = 0.55 * 0.44 * 0.012 * 2700.0
_cache: dict = {}


def _run(job):
    if job not in _cache:
        _cache[job] = extract(SAMPLES / f"{job}.frd")
    return _cache[job]


@pytest.mark.parametrize("job", ["plate_free", "plate_hub_clamped"])
def test_plate_has_8_modes_up_to_800_hz_and_agrees_with_ccx(job):
    model, report = _run(job)
    assert model.n_modes == 8 and 150.0 < model.frequency[0] and model.frequency[-1] < 800.0
    assert abs(model.mass - MASS) <= 1e-12 * MASS
    assert report.crosscheck and not [k for k, row in report.crosscheck.items() if row.above]
    # C3D20 on bricks: ccx's 3x3x3 mass rule is exact, so its mass normalisation is
    # fe2flex's exact modal mass (what lets Exudyn be given ccx's mass matrix)
    assert np.abs(model.modal_mass - np.eye(8)).max() < 1e-12


def test_free_plate_modes_carry_no_momentum_hub_clamped_ones_do():
    # docs/theory.md §2.8: free-free elastic modes are mass-orthogonal to the rigid
    # motions (L = 0, S = 0 about the centre of mass); clamped ones are not
    free, _ = _run("plate_free")
    clamped, _ = _run("plate_hub_clamped")
    scale = np.sqrt(MASS)            # |L_i| <= sqrt(M m_ii) (Cauchy-Schwarz), m_ii = 1
    assert np.abs(free.L).max() < 1e-6 * scale and np.abs(free.S).max() < 1e-6 * scale
    assert np.abs(clamped.L).max() > 0.5 * scale and np.abs(clamped.S).max() > 0.1 * scale
