"""SurfaceMesh.nearest: the surface point nearest a location, refused when it is
further away than the surface's whole size (the location is then in other units
or axes than the model's: a point inside a solid body is at most about half its
size from the surface)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from fe2flex.errors import ParameterError
from fe2flex.model import SurfaceMesh


def unit_cube_corners() -> SurfaceMesh:
    pts = np.array(list(itertools.product((0.0, 1.0), repeat=3)))
    return SurfaceMesh(pts, np.array([[0, 1, 2]]), np.zeros((0, 8, 3)))


def test_the_centre_of_a_unit_cube_takes_a_corner_at_half_its_diagonal():
    i, d = unit_cube_corners().nearest([0.5, 0.5, 0.5], "p")
    assert d == pytest.approx(np.sqrt(3) / 2, rel=1e-15)        # sqrt(3 * 0.5^2), under the size 1 m


def test_a_location_beyond_the_surface_size_is_refused_naming_the_parameter():
    # (2.5, 0.5, 0.5): the nearest corners are sqrt(1.5^2 + 2 * 0.5^2) = 1.66 m away, over 1 m
    with pytest.raises(ParameterError) as e:
        unit_cube_corners().nearest([2.5, 0.5, 0.5], "near")
    assert e.value.parameter == "near"
    assert "is 1.66 m from it, more than the surface's whole size (1 m)" in str(e.value)


def test_a_location_just_within_the_surface_size_is_taken():
    i, d = unit_cube_corners().nearest([2.0, 1.0, 1.0], "p")     # 1 m from corner (1, 1, 1): the limit itself
    assert (i, d) == (7, 1.0)
