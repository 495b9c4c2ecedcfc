"""The SwRI namelist reader and its error messages."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aircraftverse.errors import PhysicsError
from aircraftverse.physics import parse_namelist
from aircraftverse.physics.namelist import model_from_namelist


SMALL = """&aircraft_data
   aircraft%cname='T'   ! a comment
   aircraft%num_wings = 0, aircraft%num_propellers = 1
   aircraft%mass = 2.0
   aircraft%x_cm = 0.0  aircraft%y_cm = 0.0  aircraft%z_cm = 0.0
   aircraft%Ixx = 5.d4  aircraft%Iyy = 5.d4  aircraft%Izz = 9.0d4
   aircraft%num_batteries = 1
   propeller(1)%prop_fname = 'x/PER3_TEST.dat'
   propeller(1)%x = 0.0  propeller(1)%y = 0.0  propeller(1)%z = -50.0
   propeller(1)%nx = 0.0 propeller(1)%ny = 0.0 propeller(1)%nz = -1.0
   propeller(1)%radius = 150.0  propeller(1)%spin = 1  propeller(1)%Ir = 100.0
   propeller(1)%Rw = 0.05  propeller(1)%KV = 500.0  propeller(1)%KT = 0.019
   propeller(1)%I_max = 40.0  propeller(1)%I_idle = 1.0  propeller(1)%maxpower = 800.0
   propeller(1)%icontrol = 1  propeller(1)%ibattery = 1
   battery(1)%voltage = 14.8  battery(1)%capacity = 5000.0  battery(1)%C_Continuous = 25.0
/
"""


def _table(name):
    from aircraftverse.catalog import PropellerTable

    assert name.endswith("PER3_TEST.dat")
    return PropellerTable(j=[0.0, 1.0], omega_rad_s=[100.0, 2000.0], ct=[[0.1, 0.0], [0.1, 0.0]],
                          cp=[[0.05, 0.02], [0.05, 0.02]])


def test_parse_values_and_units():
    nl = parse_namelist(SMALL)
    assert nl["group"] == "aircraft_data"
    assert nl["aircraft"]["ixx"] == 5e4 and nl["aircraft"]["cname"] == "T"
    assert nl["propeller"][1]["spin"] == 1 and isinstance(nl["propeller"][1]["spin"], int)
    m = model_from_namelist(nl, table_loader=_table)
    assert m.inertia_kg_m2[0, 0] == pytest.approx(0.05)
    p = m.propellers[0]
    assert p.diameter_m == pytest.approx(0.3) and p.position_m[2] == pytest.approx(-0.05)
    assert p.rotor_inertia_kg_m2 == pytest.approx(1e-4) and p.channel == 0 and p.table_name == "PER3_TEST.dat"


@pytest.mark.parametrize(
    "edit, where",
    [
        (("propeller(1)%KV = 500.0", "propeller(1)%KV = fast"), "line 12"),
        (("aircraft%mass = 2.0", ""), "aircraft%mass"),
        (("propeller(1)%icontrol = 1", "propeller(1)%icontrol = 0"), "propeller(1)%icontrol"),
        (("aircraft%mass = 2.0", "aircraft%mass = 2.0\n   aircraft%mass = 3.0"), "line 5"),
        (("/\n", ""), "end of file"),
        (("propeller(1)%radius = 150.0", "propeller(1)%radius = -150.0"), "propeller(1)"),
    ],
)
def test_errors_name_file_and_location(edit, where):
    text = SMALL.replace(*edit)
    with pytest.raises(PhysicsError) as info:
        model_from_namelist(parse_namelist(text, file="t.inp"), file="t.inp", table_loader=_table)
    msg = str(info.value)
    assert msg.startswith("t.inp: ") and where in msg


def test_swri_example_reads(swri_model):
    m = swri_model
    assert m.mass_kg == pytest.approx(6.04371160303512)
    assert len(m.propellers) == 8 and len(m.wings) == 2 and m.n_controls == 6
    assert m.drag_areas_m2[0] == pytest.approx(0.04885017953413837)
    assert m.wings[0].lift_slope_per_rad == pytest.approx(0.101 * 180 / math.pi)
    assert [p.channel for p in m.propellers] == [3, 3, 1, 1, 2, 2, 0, 0]
    assert np.allclose(m.propellers[0].axis, [1, 0, 0])
    assert m.weight_N == pytest.approx(59.2283745, rel=1e-7)  # "Downward force (N) = mg" (printed in single precision)
