"""The closed-form fuselage centroid against the solid that geometry.shapes builds."""

import numpy as np
import pytest

from aircraftverse.geometry.massprops import mesh_mass_properties
from aircraftverse.geometry.partshape import fuselage
from aircraftverse.geometry.shapes import fuselage_centroid_mm, manifold_arrays, to_manifold


@pytest.mark.parametrize("dims", [
    {"length": 106.0, "vert_diameter": 52.5, "horz_diameter": 347.4, "floor_height": 8.8, "wall": 3.0},
    {"length": 210.0, "vert_diameter": 139.5, "horz_diameter": 384.9, "floor_height": 23.2, "wall": 3.0},
    {"length": 40.0, "vert_diameter": 300.0, "horz_diameter": 120.0, "floor_height": 60.0, "wall": 5.0},
])
def test_fuselage_centroid_matches_the_solid(dims):
    _vol, com, _inertia = mesh_mass_properties(*manifold_arrays(to_manifold(fuselage(dims))))
    mine = fuselage_centroid_mm(dims)
    # the mesh is a 32-gon approximation of the capsule: agree to 2 % of the diameter
    assert np.allclose(mine, com, atol=0.02 * dims["vert_diameter"])
    assert mine[2] > 0  # the solid floor pulls it down (CAD z down)
