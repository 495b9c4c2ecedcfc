"""The two files of a flight analysis, described once: the ``output.json`` keys and the ``trims.npy`` columns.

Both keep the AircraftVerse names verbatim (fdm-spec §1.10–1.11 and §2; ``DataDemo.ipynb``), each with its
unit: :data:`OUTPUT_UNITS` maps every ``output.json`` key to its unit, in the dataset's key order, and
:data:`TRIMS_SPEC` lists the ``trims.npy`` columns in file order with their unit, the decimals the FDM prints
and the :class:`~aircraftverse.physics.sweep.TrimPoint` field each comes from. The other names
(:data:`OUTPUT_KEYS`, :data:`TRIMS_COLUMNS`, :data:`TRIMS_UNITS`, :data:`TRIMS_DECIMALS`) are views of these two.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import NamedTuple

__all__ = [
    "HEADLINE_KEYS", "HOVER_TIME", "INTERFERENCES", "MASS", "MAX_DISTANCE", "MAX_SPEED", "OUTPUT_KEYS", "OUTPUT_UNITS",
    "TRIMS_COLUMNS", "TRIMS_DECIMALS", "TRIMS_SPEC", "TRIMS_UNITS", "FlightMetrics", "TrimsColumnSpec",
]

#: The headline ``output.json`` keys (the paper's labels), spelled once: every other module uses these names.
MASS, HOVER_TIME, MAX_DISTANCE, MAX_SPEED, INTERFERENCES = "Mass", "Hover_Time", "Max_Distance", "Max_Speed", \
    "Interferences"
#: The headline keys in the order the reports show them.
HEADLINE_KEYS: tuple[str, ...] = (MASS, HOVER_TIME, MAX_SPEED, MAX_DISTANCE, INTERFERENCES)

#: The 16 keys of an AircraftVerse ``output.json`` → their unit (``-`` for ratios and counts), in the dataset's order.
OUTPUT_UNITS: Mapping[str, str] = MappingProxyType({
    INTERFERENCES: "-", MASS: "kg", "Batt_amps_ratio_MFD": "-", "Batt_amps_ratio_MxSpd": "-",
    "Distance_MxSpd": "m", MAX_DISTANCE: "m", HOVER_TIME: "s", MAX_SPEED: "m/s", "Max_uc_at_MFD": "-",
    "Mot_amps_ratio_MFD": "-", "Mot_amps_ratio_MxSpd": "-", "Mot_power_ratio_MFD": "-",
    "Mot_power_ratio_MxSpd": "-", "Power_MFD": "W", "Power_MxSpd": "W", "Speed_MFD": "m/s",
})
#: The 16 keys of an AircraftVerse ``output.json``, in the dataset's order.
OUTPUT_KEYS: tuple[str, ...] = tuple(OUTPUT_UNITS)


def _number(value) -> float:
    """An ``output.json`` value as a float: NaN when missing or not a number."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return math.nan
    return float(value)


@dataclass(frozen=True)
class FlightMetrics:
    """The headline figures of one ``output.json`` (NaN where the file lacks one or holds no number).

    Attributes
    ----------
    mass_kg
        ``Mass`` [kg].
    hover_time_s
        ``Hover_Time`` [s] (0: cannot hover).
    max_distance_m
        ``Max_Distance`` [m] (0: trims at no speed).
    max_speed_m_s
        ``Max_Speed`` [m/s].
    interferences
        ``Interferences``: intersecting part pairs [-].
    """

    mass_kg: float = math.nan
    hover_time_s: float = math.nan
    max_distance_m: float = math.nan
    max_speed_m_s: float = math.nan
    interferences: float = math.nan

    #: field → ``output.json`` key
    KEYS = MappingProxyType({"mass_kg": MASS, "hover_time_s": HOVER_TIME, "max_distance_m": MAX_DISTANCE,
                             "max_speed_m_s": MAX_SPEED, "interferences": INTERFERENCES})

    @classmethod
    def from_output(cls, output: Mapping) -> "FlightMetrics":
        """The metrics of a parsed ``output.json`` (a mapping of its keys)."""
        return cls(**{f: _number(output.get(key)) for f, key in cls.KEYS.items()})

    @property
    def hovers(self) -> bool:
        """Whether the design hovers (``Hover_Time`` > 0)."""
        return self.hover_time_s > 0

    @property
    def flies(self) -> bool:
        """Whether the flight model found any trim: hover, a speed or a distance that is not 0."""
        return any(v != 0 and not math.isnan(v) for v in (self.hover_time_s, self.max_speed_m_s, self.max_distance_m))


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
