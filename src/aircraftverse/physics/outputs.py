"""The two files of a flight analysis, described once: the ``output.json`` keys and the ``trims.npy`` columns.

Both keep the AircraftVerse names verbatim (fdm-spec §1.10–1.11 and §2; ``DataDemo.ipynb``), each with its
unit: :data:`OUTPUT_UNITS` maps every ``output.json`` key to its unit, in the dataset's key order, and
:data:`TRIMS_SPEC` lists the ``trims.npy`` columns in file order with their unit, the decimals the FDM prints
and the :class:`~aircraftverse.physics.sweep.TrimPoint` field each comes from. The other names
(:data:`OUTPUT_KEYS`, :data:`TRIMS_COLUMNS`, :data:`TRIMS_UNITS`, :data:`TRIMS_DECIMALS`) are views of these two.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import NamedTuple

__all__ = [
    "OUTPUT_KEYS", "OUTPUT_UNITS", "TRIMS_COLUMNS", "TRIMS_DECIMALS", "TRIMS_SPEC", "TRIMS_UNITS", "TrimsColumnSpec",
]

#: The 16 keys of an AircraftVerse ``output.json`` → their unit (``-`` for ratios and counts), in the dataset's order.
OUTPUT_UNITS: Mapping[str, str] = MappingProxyType({
    "Interferences": "-", "Mass": "kg", "Batt_amps_ratio_MFD": "-", "Batt_amps_ratio_MxSpd": "-",
    "Distance_MxSpd": "m", "Max_Distance": "m", "Hover_Time": "s", "Max_Speed": "m/s", "Max_uc_at_MFD": "-",
    "Mot_amps_ratio_MFD": "-", "Mot_amps_ratio_MxSpd": "-", "Mot_power_ratio_MFD": "-",
    "Mot_power_ratio_MxSpd": "-", "Power_MFD": "W", "Power_MxSpd": "W", "Speed_MFD": "m/s",
})
#: The 16 keys of an AircraftVerse ``output.json``, in the dataset's order.
OUTPUT_KEYS: tuple[str, ...] = tuple(OUTPUT_UNITS)


class TrimsColumnSpec(NamedTuple):
    """One column of ``trims.npy``."""

    name: str       #: the AircraftVerse column name
    unit: str       #: its unit (``deg`` for the pitch angle, ``-`` for ratios)
    decimals: int   #: decimals the FDM prints it with (Fortran format (f11.2, 3f12.2, 6f11.2, 3f10.3))
    field: str      #: the :class:`~aircraftverse.physics.sweep.TrimPoint` field it holds


#: The ``trims.npy`` columns in file order.
TRIMS_SPEC: tuple[TrimsColumnSpec, ...] = tuple(TrimsColumnSpec(*c) for c in (
    ("distance", "m", 2, "distance_m"),
    ("flight_time", "s", 2, "flight_time_s"),
    ("pitch_angle", "deg", 2, "pitch_deg"),
    ("max_uc", "-", 2, "max_uc"),
    ("thrust", "N", 2, "thrust_N"),
    ("lift", "N", 2, "lift_N"),
    ("drag", "N", 2, "drag_N"),
    ("current", "A", 2, "current_A"),
    ("total_power", "W", 2, "total_power_W"),
    ("frac_amp", "-", 3, "frac_amp"),
    ("frac_pow", "-", 3, "frac_pow"),
    ("frac_current", "-", 3, "frac_current"),
))
#: Column names of ``trims.npy`` (AircraftVerse ``DataDemo.ipynb``), in file order.
TRIMS_COLUMNS: tuple[str, ...] = tuple(c.name for c in TRIMS_SPEC)
#: Units of the ``trims.npy`` columns, in file order.
TRIMS_UNITS: tuple[str, ...] = tuple(c.unit for c in TRIMS_SPEC)
#: Decimals of each ``trims.npy`` column, in file order.
TRIMS_DECIMALS: tuple[int, ...] = tuple(c.decimals for c in TRIMS_SPEC)
