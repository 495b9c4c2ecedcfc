"""The placed assembly: every part of a design with its frame, dimensions and mass source."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from .frames import Frame

PartKind = Literal[
    "orient", "hub", "tube", "side_flange", "axial_flange", "motor", "propeller", "wing", "servo",
    "fuselage", "battery", "sensor", "cargo_case", "cargo", "battery_controller",
]


@dataclass(eq=False)
class Part:
    """One netlist instance placed in the CAD frame.

    Attributes
    ----------
    name
        Netlist instance name (``Motor_3``, ``Arm_10403_1`` …); STEP product names are its upper case.
    kind
        Geometric kind (decides the shape, the mass model and the drag primitive).
    type, choice
        Netlist component type and choice.
    frame
        The part frame, identical to the Creo STEP ``AXIS2_PLACEMENT_3D`` of the instance [mm].
    dims
        Shape dimensions [mm] (keys per kind; see docs/geometry.md).
    mass_kg
        Catalog mass for bought parts [kg]; None for parametric parts whose mass comes from material.
    mounted_on
        Name of the part it is attached to (netlist neighbour it was placed from), or None.
    """

    name: str
    kind: PartKind
    type: str
    choice: str
    frame: Frame
    dims: dict[str, float] = field(default_factory=dict)
    mass_kg: float | None = None
    mounted_on: str | None = None
    info: dict = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Propulsor:
    """A motor + propeller pair as the flight-dynamics model needs it.

    ``position_mm`` is the propeller origin (thrust point) and ``thrust_axis`` the unit vector from the
    motor towards the propeller (CAD frame, z down). ``direction`` is the netlist ``Direction``
    parameter (+1 / −1, the spin sense) and ``prop_type`` the ``Prop_type`` parameter.
    """

    motor: str
    propeller: str
    motor_choice: str
    propeller_choice: str
    position_mm: np.ndarray
    thrust_axis: np.ndarray
    motor_position_mm: np.ndarray
    diameter_mm: float
    direction: int
    prop_type: int


@dataclass(frozen=True, eq=False)
class WingInfo:
    """A wing for the flight-dynamics model (CAD frame, mm).

    ``position_mm`` is the quarter-chord point of the mean section (mid span), ``normal`` the unit
    thickness axis of the wing frame, ``span_axis`` the unit spanwise axis and ``chord_axis`` the
    unit chordwise axis (leading → trailing edge).
    """

    name: str
    choice: str
    position_mm: np.ndarray
    normal: np.ndarray
    span_axis: np.ndarray
    chord_axis: np.ndarray
    span_mm: float
    chord1_mm: float
    chord2_mm: float
    naca: str
    load: float
    servo: str | None


@dataclass(eq=False)
class Assembly:
    """All placed parts of one design (in netlist/walk order) plus the propulsion and wing views."""

    name: str
    parts: list[Part]
    propulsors: list[Propulsor] = field(default_factory=list)
    wings: list[WingInfo] = field(default_factory=list)
    contacts: set[frozenset[str]] = field(default_factory=set)
    """Pairs of part names that touch by design (netlist neighbours and mounts)."""

    def __post_init__(self) -> None:
        self._by_name = {p.name: p for p in self.parts}

    def __getitem__(self, name: str) -> Part:
        return self._by_name[name]

    def __contains__(self, name: str) -> bool:
        return name in self._by_name

    def __iter__(self):
        return iter(self.parts)

    def __len__(self) -> int:
        return len(self.parts)

    def of_kind(self, *kinds: str) -> list[Part]:
        """Parts of the given kinds, in order."""
        return [p for p in self.parts if p.kind in kinds]
