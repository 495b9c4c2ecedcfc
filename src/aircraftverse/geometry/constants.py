"""Placement constants of the AircraftVerse CAD parts [mm] (spec §4.1).

They were derived from the ``Geom.stp`` frames of the reference designs (spec §4). The dimensions and
masses of the parts themselves (tubes, hubs, flanges, fuselage wall, sensors, servos, cargo) come from the
:class:`~aircraftverse.catalog.Catalog` records (:func:`.placement.mm` converts their metres).
"""

from __future__ import annotations

HUB_CONNECTOR_RADIUS = 10.16
"""Hub centre → mating face of every ``0394od_para_hub_N`` [mm] (0.4 in)."""
MAIN_HUB_CENTRE = (0.0, 0.0, 10.16)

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

FUSELAGE_BOTTOM_Z = 2.0
"""Lowest point of the capsule fuselage (2 mm below the hub top face z = 0) [mm]."""

CARGO_CASE_ORIGIN = (0.0, 0.0, 175.32)
CARGO_ORIGIN = (0.0, 0.0, 59.82)
SERVO_SIZE = (40.0, 20.0, 38.0)
"""Nominal servo box (length, thickness, height) [mm] used for the shape; the mass is the catalog's."""
