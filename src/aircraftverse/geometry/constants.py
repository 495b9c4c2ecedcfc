"""Fixed dimensions of the AircraftVerse CAD parts [mm, kg] (spec §4.1, corpus ``corpus_data.json``).

Placement constants were derived from the ``Geom.stp`` frames of the reference designs (spec §4);
structural-part dimensions and the masses of the fixed bought parts are the corpus figures.
"""

from __future__ import annotations

HUB_CONNECTOR_RADIUS = 10.16
"""Hub centre → mating face of every ``0394od_para_hub_N`` [mm] (0.4 in)."""
MAIN_HUB_CENTRE = (0.0, 0.0, 10.16)
HUB_DIAMETER = 10.0076
"""``0394od_para_hub_N`` DIAMETER (the tube OD it accepts) [mm]."""

TUBE_OD = 10.0076
TUBE_ID = 7.3152

SIDE_FLANGE_BACK = 10.16
"""Side flange: axis point this far back from the tube end [mm]."""
SIDE_FLANGE_ORIGIN_DROP = 27.0933333333
"""Side flange origin this far below the tube axis (−roll direction) [mm]."""
SIDE_FLANGE_MOTOR_BASE = 16.7216666667
"""Motor base plane this far above the tube axis (along roll) [mm]."""
AXIAL_FLANGE_BACK = 22.0133333333
"""Axial flange origin this far before the tube end [mm]."""
AXIAL_FLANGE_MOTOR_BASE = 21.8016666667
"""Axial flange: motor base this far beyond the tube end [mm]."""
FLANGE_BOX = 40.64
FLANGE_OD = 10.16

FUSELAGE_BOTTOM_Z = 2.0
"""Lowest point of the capsule fuselage (2 mm below the hub top face z = 0) [mm]."""
FUSELAGE_WALL = 3.0
"""capsule_fuselage WALL_THICKNESS [mm] (corpus)."""

CARGO_CASE_ORIGIN = (0.0, 0.0, 175.32)
CARGO_ORIGIN = (0.0, 0.0, 59.82)
CARGO_SIZE = (250.0, 250.0, 125.0)
"""Cargo LENGTH, WIDTH, HEIGHT [mm] (corpus)."""
CARGO_CASE_SIZE = (250.0, 250.0, 125.0)
CARGO_CASE_ROD_OD = 10.0
CARGO_CASE_MASS = 0.1
CARGO_MASS_DEFAULT = 0.5

SENSORS = {
    # choice: (LENGTH, WIDTH, HEIGHT) [mm], WEIGHT [kg]
    "RpmTemp": ((29.0, 20.0, 2.0), 0.0067),
    "Autopilot": ((84.0, 44.0, 12.0), 0.049),
    "Current": ((31.1, 18.3, 6.0), 0.0201),
    "Voltage": ((35.0, 23.0, 6.0), 0.006),
    "GPS": ((60.0, 60.0, 15.8), 0.033),
    "Variometer": ((31.1, 18.3, 6.0), 0.0031),
}
SERVO_SIZE = (40.0, 20.0, 38.0)
"""Nominal servo box (length, thickness, height) [mm] used for the shape; mass is the catalog WEIGHT."""
SERVO_MASS_DEFAULT = 0.045
