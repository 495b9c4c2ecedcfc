"""Frozen record types of the catalog: motors, batteries, propellers, airfoils and the other parts.

Every physical field is SI (m, kg, A, V, W, Ω, rad/s) and carries its unit in its name; the few
non-SI fields say so too (``kv_rpm_per_V``, ``capacity_mAh``, ``*_deg``). Every record keeps the
exact source numbers next to the SI fields:

* ``raw``: the AircraftVerse corpus attributes (``corpus_dic``) with their original float values,
  units and attribute order — what the AircraftVerse tokenizer encodes;
* ``properties`` (strings, verbatim): the SwRI component-corpus properties (``corpus_data.json``);
* ``parameters``: the CAD parameters with their default and range, as :class:`ParameterSpec`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

from ..errors import CatalogError
from .propeller_table import PropellerTable

__all__ = [
    "Airfoil",
    "Battery",
    "BatteryController",
    "CadComponent",
    "Cargo",
    "CargoCase",
    "Flange",
    "FrozenMap",
    "Fuselage",
    "Hub",
    "Motor",
    "Orient",
    "ParameterSpec",
    "Part",
    "PropMotorPair",
    "Propeller",
    "Sensor",
    "Servo",
    "Tube",
    "WingPart",
]


class FrozenMap(Mapping):
    """A small immutable, hashable, insertion-ordered mapping (used for raw attribute dicts).

    Parameters
    ----------
    items
        A mapping or an iterable of ``(key, value)`` pairs; values must be hashable.
    """

    __slots__ = ("_d", "_hash")

    def __init__(self, items=()):
        self._d = dict(items)
        self._hash = None

    def __getitem__(self, key):
        return self._d[key]

    def __iter__(self) -> Iterator:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __contains__(self, key) -> bool:
        return key in self._d

    def __hash__(self) -> int:
        if self._hash is None:
            self._hash = hash(tuple(self._d.items()))
        return self._hash

    def __eq__(self, other) -> bool:
        if isinstance(other, FrozenMap):
            return self._d == other._d
        if isinstance(other, Mapping):
            return self._d == dict(other)
        return NotImplemented

    def __repr__(self) -> str:
        return f"FrozenMap({self._d!r})"

    def to_dict(self) -> dict:
        """Return a plain (mutable) ``dict`` copy in the same order."""
        return dict(self._d)


@dataclass(frozen=True)
class ParameterSpec:
    """A CAD parameter of a SwRI component: default and allowed range, verbatim strings.

    Attributes
    ----------
    assigned
        Default value as written in the corpus (e.g. ``"10.0076"``), or None.
    minimum
        Lower bound as written, or None.
    maximum
        Upper bound as written, or None.
    """

    assigned: str | None = None
    minimum: str | None = None
    maximum: str | None = None

    @staticmethod
    def _num(text: str | None) -> float | None:
        """Parse a corpus number; None when absent or not numeric."""
        if text is None:
            return None
        try:
            return float(text)
        except ValueError:
            return None

    @property
    def default(self) -> float | None:
        """The default as a float (None when absent or not numeric, e.g. ``"0012"`` is 12.0)."""
        return self._num(self.assigned)

    @property
    def bounds(self) -> tuple[float | None, float | None]:
        """``(minimum, maximum)`` as floats (None where not given)."""
        return self._num(self.minimum), self._num(self.maximum)


@dataclass(frozen=True)
class Motor:
    """A brushless motor of the AircraftVerse corpus (146 of them).

    Attributes
    ----------
    name
        Corpus name, e.g. ``"t_motor_AT3530KV580"``.
    mass_kg
        Mass (``WEIGHT``) [kg].
    kv_rpm_per_V
        Speed constant (``KV``) [rpm/V].
    kv_rad_s_per_V
        The same in SI, ``KV·2π/60`` [rad/(s*V)].
    kt_Nm_per_A
        Torque constant (``KT``; given separately, not forced to 1/Kv) [N*m/A].
    km_Nm_per_sqrtW
        Motor constant (``KM``) [N*m/sqrt(W)].
    resistance_ohm
        Winding resistance: corpus ``INTERNAL_RESISTANCE`` [mΩ] divided by 1000 when > 1, as
        the SwRI FDM does [Ω].
    idle_current_A
        No-load current at 10 V (``IO_IDLE_CURRENT_10V``) [A].
    max_current_A
        Maximum current (``MAX_CURRENT``) [A].
    max_power_W
        Maximum power [W], from the SwRI corpus that the FDM read (``corpus_data.json``); for
        three motors the AircraftVerse ``corpus_dic`` has 0 here (kept in ``raw``).
    can_diameter_m, can_length_m
        Rotor can size (``CAN_DIAMETER``, ``CAN_LENGTH``) [m].
    length_m
        Body length (``LENGTH``; drives the 3D placement) [m].
    total_length_m
        Length including the shaft (``TOTAL_LENGTH``) [m].
    shaft_diameter_m
        Shaft diameter (``SHAFT_DIAMETER``) [m].
    min_cells, max_cells
        LiPo cell-count range (``Min_Cells``, ``Max_Cells``) [-].
    esc_bec_class
        ESC/BEC class 1–3 (``ESC_BEC_Class``) [-].
    cost_usd
        Price (``COST``) [USD].
    raw
        The 17 ``corpus_dic`` attributes, original values, units and order.
    properties
        The SwRI corpus properties, verbatim strings (includes e.g. ``PROP_SIZE_REC``).
    """

    name: str
    mass_kg: float
    kv_rpm_per_V: float
    kv_rad_s_per_V: float
    kt_Nm_per_A: float
    km_Nm_per_sqrtW: float
    resistance_ohm: float
    idle_current_A: float
    max_current_A: float
    max_power_W: float
    can_diameter_m: float
    can_length_m: float
    length_m: float
    total_length_m: float
    shaft_diameter_m: float
    min_cells: int
    max_cells: int
    esc_bec_class: int
    cost_usd: float
    raw: FrozenMap = field(repr=False)
    properties: FrozenMap = field(repr=False)


@dataclass(frozen=True)
class Battery:
    """A LiPo/Li-ion battery pack of the AircraftVerse corpus (56 of them).

    Attributes
    ----------
    name
        Corpus name, e.g. ``"TurnigyGraphene6000mAh6S75C"``.
    mass_kg
        Mass (``WEIGHT``) [kg].
    capacity_mAh
        Capacity (``CAPACITY``) [mA*h]; ``capacity_mAh * 3.6`` is in coulombs.
    voltage_V
        Nominal voltage (``VOLTAGE``; no sag in the FDM) [V].
    cells_series, cells_parallel
        Cell arrangement from the SwRI ``NUMBER_OF_CELLS`` (``"6S1P"`` → 6, 1) [-].
    cont_discharge_rate_C, peak_discharge_rate_C
        Continuous / peak discharge rate in multiples of the capacity per hour [1/h]; the
        continuous current limit is ``cont_discharge_rate_C * capacity_mAh / 1000`` [A].
    pack_resistance_ohm
        Pack resistance (``PACK_RESISTANCE`` [mΩ] / 1000; unused by the FDM) [Ω].
    length_m, width_m, thickness_m
        Pack size (``LENGTH``, ``WIDTH``, ``THICKNESS``; drive the fuselage sizing) [m].
    chemistry
        SwRI ``CHEMISTRY_TYPE`` (``"LiPo"``, ``"LiHv"``, ``"LiIon"``).
    cost_usd
        Price (``COST``) [USD].
    raw
        The 10 ``corpus_dic`` attributes, original values, units and order.
    properties
        The SwRI corpus properties, verbatim strings.
    """

    name: str
    mass_kg: float
    capacity_mAh: float
    voltage_V: float
    cells_series: int
    cells_parallel: int
    cont_discharge_rate_C: float
    peak_discharge_rate_C: float
    pack_resistance_ohm: float
    length_m: float
    width_m: float
    thickness_m: float
    chemistry: str
    cost_usd: float
    raw: FrozenMap = field(repr=False)
    properties: FrozenMap = field(repr=False)

    @property
    def continuous_current_A(self) -> float:
        """Continuous current limit ``C_cont · capacity/1000`` [A]."""
        return self.cont_discharge_rate_C * self.capacity_mAh / 1000.0


@dataclass(frozen=True)
class Propeller:
    """An APC propeller of the AircraftVerse corpus (348 of them) with its PER3 table.

    Attributes
    ----------
    name
        Corpus name ``apc_propellers_<D>x<P><suffix>`` (inches, ``_`` as decimal point).
    diameter_m
        Diameter (``DIAMETER``) [m].
    pitch_m
        Pitch (``PITCH``) [m].
    hub_thickness_m
        Hub thickness (``HUB_THICKNESS``; prop origin offset above the motor) [m].
    shaft_diameter_m
        Bore (``SHAFT_DIAMETER``) [m].
    mass_kg
        Mass (``WEIGHT``) [kg].
    performance_file
        Name of the APC PER3 file (SwRI ``Performance_File``), e.g. ``"PER3_18x8.dat"``.
    raw
        The 5 ``corpus_dic`` attributes, original values, units and order.
    properties
        The SwRI corpus properties, verbatim strings.
    table
        The raw (unscaled) :class:`PropellerTable`, built on first access.
    """

    name: str
    diameter_m: float
    pitch_m: float
    hub_thickness_m: float
    shaft_diameter_m: float
    mass_kg: float
    performance_file: str
    raw: FrozenMap = field(repr=False)
    properties: FrozenMap = field(repr=False)
    table_source: Any = field(default=None, repr=False, compare=False)
    """Where :attr:`table` comes from: a :class:`PropellerTable`, a zero-argument callable
    returning one, or None (no table)."""

    @cached_property
    def table(self) -> PropellerTable:
        """The raw PER3 :class:`PropellerTable` of this propeller (built once, then cached)."""
        src = self.table_source
        if isinstance(src, PropellerTable):
            return src
        if src is None:
            raise CatalogError(f"propeller {self.name!r} has no performance table")
        return src()


@dataclass(frozen=True)
class Airfoil:
    """A NACA 4-digit airfoil of ``Aero_Corpus.csv`` (68 of them).

    Attributes
    ----------
    profile
        The 4-digit profile string, e.g. ``"0012"`` (the catalog key).
    name
        ``"NACA 0012"``.
    cl_max
        Maximum lift coefficient (``CL Max``) [-].
    alpha_cl_max_deg
        Angle of attack at CL max [deg].
    alpha_zero_lift_deg
        Angle of attack at zero lift (``AoA @ L0``) [deg].
    cl_alpha_per_deg
        Lift-curve slope (``dCl/dAoA Slope``) [1/deg].
    cd0_min
        Minimum zero-lift drag coefficient (``CD0 Min``) [-].
    cl_max_over_cd0_min
        ``CL Max / CD0 Min`` [-].
    cm0
        Zero-lift pitching-moment coefficient (``CM0``) [-].
    cd_min
        Minimum drag coefficient (``CD Min``) [-].
    ld_max
        Maximum lift-to-drag ratio (``(L/D) Max``) [-].
    cl_at_ld_max
        Lift coefficient at (L/D) max [-].
    raw
        All CSV columns, original headers and numbers, in file order.
    """

    profile: str
    name: str
    cl_max: float
    alpha_cl_max_deg: float
    alpha_zero_lift_deg: float
    cl_alpha_per_deg: float
    cd0_min: float
    cl_max_over_cd0_min: float
    cm0: float
    cd_min: float
    ld_max: float
    cl_at_ld_max: float
    raw: FrozenMap = field(repr=False)

    @property
    def cl_alpha_per_rad(self) -> float:
        """Lift-curve slope in SI [1/rad]."""
        return self.cl_alpha_per_deg * 180.0 / math.pi


@dataclass(frozen=True)
class Part:
    """A SwRI corpus part (structure, sensor, servo, …) with its CAD interface.

    Attributes
    ----------
    name
        Model name, e.g. ``"0394OD_para_tube"`` (the ``component_choice`` of the netlist).
    component_type
        SwRI class, e.g. ``"Tube"`` (the ``component_type`` of the netlist).
    connectors
        Connector names, sorted as in the corpus.
    parameters
        CAD parameter name → :class:`ParameterSpec` (default and range).
    properties
        Corpus properties, verbatim strings.
    cad_part
        Creo part file name (``corpus_static_dump.json``), or None if unknown.
    cad_connectors
        Connector name → CAD coordinate-system name (``corpus_static_dump.json``; may be partial).
    """

    name: str
    component_type: str
    connectors: tuple = field(repr=False)
    parameters: FrozenMap = field(repr=False)
    properties: FrozenMap = field(repr=False)
    cad_part: str | None = field(repr=False)
    cad_connectors: FrozenMap = field(repr=False)


@dataclass(frozen=True, kw_only=True)
class Tube(Part):
    """A carbon-fibre para-tube (0281/0394/05 OD); the 0394 size is the one UAV2 uses.

    Attributes
    ----------
    od_m
        Outer diameter (``OD``) [m].
    id_m
        Inner diameter (``ID``) [m]. The corpus gives no density or mass per length.
    """

    od_m: float
    id_m: float

    @property
    def wall_area_m2(self) -> float:
        """Annular cross-section area ``π(OD² − ID²)/4`` [m^2]."""
        return math.pi * (self.od_m**2 - self.id_m**2) / 4.0


@dataclass(frozen=True, kw_only=True)
class Flange(Part):
    """A para-flange (tube-to-motor adapter); no mass is given in the corpus.

    Attributes
    ----------
    box_m
        Edge of the flange box (``BOX``) [m].
    od_m
        Tube bore (``OD``) [m].
    """

    box_m: float
    od_m: float


@dataclass(frozen=True, kw_only=True)
class Hub(Part):
    """A ``0394od_para_hub_N`` hub (``Para_Hub_N``, N = 2…6); no mass is given in the corpus.

    Attributes
    ----------
    n_side_connectors
        Number of horizontal side connectors N (``NUMHORZCONN``) [-].
    diameter_m
        Default tube diameter parameter ``DIAMETER`` (10.0076 mm) [m].
    """

    n_side_connectors: int
    diameter_m: float


@dataclass(frozen=True, kw_only=True)
class Fuselage(Part):
    """The ``capsule_fuselage`` shell; its size comes from its CAD parameters.

    Attributes
    ----------
    wall_thickness_m
        Shell wall thickness (``WALL_THICKNESS``) [m].
    """

    wall_thickness_m: float


@dataclass(frozen=True, kw_only=True)
class Sensor(Part):
    """One of the six sensors every design carries (RpmTemp, Autopilot, Current, …).

    Attributes
    ----------
    manufacturer, model
        Vendor and product (``Manufacturer``, ``Model``), e.g. ``"Pixhawk"``, ``"Pixhawk_4"``.
    mass_kg
        Mass (``WEIGHT``) [kg].
    length_m, width_m, height_m
        Box size (``LENGTH``, ``WIDTH``, ``HEIGHT``) [m].
    """

    manufacturer: str
    model: str
    mass_kg: float
    length_m: float
    width_m: float
    height_m: float


@dataclass(frozen=True, kw_only=True)
class Servo(Part):
    """A Hitec wing servo (27 of them).

    Attributes
    ----------
    mass_kg
        Mass (``WEIGHT``) [kg].
    servo_class
        ``Servo_Class`` (``"Standard"``, ``"Micro"``, …).
    len_a_m, len_b_m, len_c_m, len_d_m, len_e_m, len_f_m
        The vendor drawing dimensions ``LENA`` … ``LENF`` [m] (``LEND`` = ``Servo_Thickness``).
    """

    mass_kg: float
    servo_class: str
    len_a_m: float
    len_b_m: float
    len_c_m: float
    len_d_m: float
    len_e_m: float
    len_f_m: float


@dataclass(frozen=True, kw_only=True)
class CargoCase(Part):
    """The cargo case under the main hub.

    Attributes
    ----------
    mass_kg
        Mass (``WEIGHT``) [kg].
    length_m, width_m, height_m
        Box size [m].
    od_m
        Mount tube diameter (``OD``) [m].
    """

    mass_kg: float
    length_m: float
    width_m: float
    height_m: float
    od_m: float


@dataclass(frozen=True, kw_only=True)
class Cargo(Part):
    """The payload carried in the cargo case (``CargoMass = 0.5`` kg in every design).

    Attributes
    ----------
    mass_kg
        Default and maximum payload mass (parameter ``WEIGHT``) [kg].
    length_m, width_m, height_m
        Box size [m].
    """

    mass_kg: float
    length_m: float
    width_m: float
    height_m: float


@dataclass(frozen=True)
class BatteryController(Part):
    """The battery controller (power bus between batteries and motors); massless in the corpus."""


@dataclass(frozen=True)
class Orient(Part):
    """The ``Orient`` pseudo-part that fixes the assembly orientation."""


@dataclass(frozen=True)
class WingPart(Part):
    """A wing CAD choice (``Wing_vert_hole`` or ``Wing_horiz_hole``) with parameter defaults."""


@dataclass(frozen=True)
class CadComponent:
    """One entry of the CAD component library ``components_v2.json``.

    Attributes
    ----------
    component_type
        E.g. ``"Tube"``.
    choices
        Allowed ``component_choice`` names, in file order (Wing has ``Wing_horiz_hole`` added).
    connectors
        Connector names.
    params
        Parameter names.
    """

    component_type: str
    choices: tuple
    connectors: tuple
    params: tuple


@dataclass(frozen=True)
class PropMotorPair:
    """A pre-screened (propeller, motor) pair of ``prop_motor_pairing.csv``.

    Attributes
    ----------
    propeller
        Propeller name.
    motor
        Motor name.
    row_id
        The unnamed first column (row id of the larger study it comes from) [-].
    """

    propeller: str
    motor: str
    row_id: int
