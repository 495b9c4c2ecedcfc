"""The aircraft as the flight-dynamics model sees it: plain, frozen data in SI units.

Frames: the body frame is *frd* (x forward, y right, z down), which is also the CAD frame of the
AircraftVerse assemblies and of the SwRI namelist (there in mm). Positions are absolute body-frame
coordinates [m]; the model refers every moment to the centre of gravity ``cg_m``.

Three ways to build an :class:`AircraftModel`:

* directly, from :class:`Propeller`, :class:`Wing` and :class:`Battery` records;
* :func:`aircraftverse.physics.namelist.model_from_namelist` — an SwRI FDM ``&aircraft_data``
  input (parsed by :func:`~aircraftverse.physics.namelist.parse_namelist`);
* :func:`aircraftverse.physics.designs.model_from_assembly` — a placed AircraftVerse design
  (geometry stage) with the catalog's motors, propellers, batteries and airfoils.

This module imports no other module of the package but :mod:`.constants`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional, Sequence

import numpy as np

from .. import _libm as libm
from .._linalg import det3, norm as vector_norm
from .constants import DEFAULT_SETTINGS, RPM_TO_RAD_S, FDMSettings

__all__ = ["Motor", "Propeller", "Wing", "Battery", "AircraftModel", "inertia_tensor", "wing_induced_drag_factor"]


def _vec3(value, name: str) -> np.ndarray:
    arr = np.array(value, dtype=np.float64).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    arr.setflags(write=False)
    return arr


def _unit3(value, name: str) -> np.ndarray:
    arr = _vec3(value, name)
    norm = vector_norm(arr)
    if not abs(norm - 1.0) < 1e-3:
        raise ValueError(f"{name} must be a unit vector (|n| = 1 within 1e-3), got {value!r} with |n| = {norm:.6g}")
    return arr


def _positive(value, name: str, *, allow_zero: bool = False) -> float:
    v = float(value)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ValueError(f"{name} must be a {'non-negative' if allow_zero else 'positive'} number, got {value!r}")
    return v


def inertia_tensor(ixx, iyy, izz, ixy=0.0, ixz=0.0, iyz=0.0) -> np.ndarray:
    """Build the symmetric inertia tensor about the CG from its six components.

    The off-diagonal arguments are the *tensor entries* as Creo and the SwRI namelist report them
    (``Ixy = −∫xy dm``); they are used as given. (Checked on the SwRI example: with this reading
    the printed straight-flight angular accelerations are reproduced to 1e-6 rad/s², with the
    opposite sign only to 3e-4.)

    Parameters
    ----------
    ixx, iyy, izz
        Moments of inertia about the CG [kg*m^2].
    ixy, ixz, iyz
        Off-diagonal tensor entries [kg*m^2].

    Returns
    -------
    (3, 3) float
        ``[[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]`` [kg*m^2].
    """
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=np.float64)


def wing_induced_drag_factor(span_m: float, area_m2: float, taper_ratio: float) -> float:
    """Induced-drag factor ``k`` of the pipeline's wing inputs (fdm-spec §1.4).

    ``k = (1 + H(TR)·AR)/(π·AR)`` with ``AR = span²/S`` and
    ``H = 0.0524 TR⁴ − 0.15 TR³ + 0.1659 TR² − 0.0706 TR + 0.0119``.

    Parameters
    ----------
    span_m
        Wing span [m].
    area_m2
        Planform area [m^2].
    taper_ratio
        chord_min / chord_max [-].

    Returns
    -------
    float
        ``k`` in ``C_D = C_D0 + k·C_L²`` [-].
    """
    ar = span_m**2 / area_m2
    tr = taper_ratio
    h = 0.0524 * libm.power(tr, 4) - 0.15 * libm.power(tr, 3) + 0.1659 * tr**2 - 0.0706 * tr + 0.0119
    return (1.0 + h * ar) / (math.pi * ar)


@dataclass(frozen=True)
class Motor:
    """A brushless DC motor with its ratings (fdm-spec §1.6); field names as in the catalog.

    Parameters
    ----------
    name
        Catalog name (informative).
    kv_rpm_per_V
        Speed constant [rpm/V].
    kt_Nm_per_A
        Torque constant, given separately (not forced to 1/Kv) [N*m/A].
    resistance_ohm
        Winding resistance [ohm].
    idle_current_A
        No-load current I0 [A].
    max_current_A
        Rated maximum current; above it the trim is excluded [A].
    max_power_W
        Rated maximum power, compared with I*V_batt [W].
    """

    name: str
    kv_rpm_per_V: float
    kt_Nm_per_A: float
    resistance_ohm: float
    idle_current_A: float
    max_current_A: float
    max_power_W: float

    def __post_init__(self):
        _positive(self.kv_rpm_per_V, "Motor.kv_rpm_per_V")
        _positive(self.kt_Nm_per_A, "Motor.kt_Nm_per_A")
        _positive(self.resistance_ohm, "Motor.resistance_ohm")
        _positive(self.idle_current_A, "Motor.idle_current_A", allow_zero=True)
        _positive(self.max_current_A, "Motor.max_current_A")
        _positive(self.max_power_W, "Motor.max_power_W", allow_zero=True)

    @property
    def kv_rad_s_per_V(self) -> float:
        """Speed constant in SI [rad/s/V]."""
        return self.kv_rpm_per_V * RPM_TO_RAD_S


@dataclass(frozen=True)
class Propeller:
    """One rotor: placement, propeller table and the motor that drives it.

    Parameters
    ----------
    name
        Component name (informative).
    position_m
        (3,) float, thrust point in the body frame (frd) [m].
    axis
        (3,) float, unit thrust direction in the body frame [-].
    spin
        +1 or -1; the reaction torque on the body is ``-spin·Q·axis`` [-].
    diameter_m
        Propeller diameter [m].
    table
        Raw (unscaled) coefficient table: any object with ``j`` (nJ,), ``omega_rad_s`` (nW,),
        ``ct`` and ``cp`` (nW, nJ), e.g. :class:`aircraftverse.catalog.PropellerTable`.
    motor
        The driving :class:`Motor`.
    channel
        0-based control channel (uc index) of the motor.
    battery
        0-based index of the battery that powers it.
    rotor_inertia_kg_m2
        Rotor inertia I_r about the shaft, used in the gyroscopic term [kg*m^2].
    table_name
        Name of the table file (informative, e.g. ``PER3_13x14.dat``).
    """

    name: str
    position_m: Any
    axis: Any
    spin: int
    diameter_m: float
    table: Any
    motor: Motor
    channel: int
    battery: int = 0
    rotor_inertia_kg_m2: float = 0.0
    table_name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "position_m", _vec3(self.position_m, f"Propeller {self.name!r} position_m"))
        object.__setattr__(self, "axis", _unit3(self.axis, f"Propeller {self.name!r} axis"))
        if self.spin not in (1, -1):
            raise ValueError(f"Propeller {self.name!r} spin must be +1 or -1, got {self.spin!r}")
        _positive(self.diameter_m, f"Propeller {self.name!r} diameter_m")
        _positive(self.rotor_inertia_kg_m2, f"Propeller {self.name!r} rotor_inertia_kg_m2", allow_zero=True)
        for attr in ("j", "omega_rad_s", "ct", "cp"):
            if not hasattr(self.table, attr):
                raise TypeError(f"Propeller {self.name!r} table must have .{attr} (a PropellerTable), "
                                f"got {type(self.table)!r}")
        if int(self.channel) != self.channel or self.channel < 0:
            raise ValueError(f"Propeller {self.name!r} channel must be a 0-based index, got {self.channel!r}")
        if int(self.battery) != self.battery or self.battery < 0:
            raise ValueError(f"Propeller {self.name!r} battery must be a 0-based index, got {self.battery!r}")


@dataclass(frozen=True)
class Wing:
    """One wing segment with its airfoil coefficients (fdm-spec §1.4).

    Parameters
    ----------
    name
        Component name (informative).
    position_m
        (3,) float, force point in the body frame [m].
    normal
        (3,) float, unit normal. A horizontal normal (ny = 0) is replaced by (0, 0, 1) as the FDM
        does, so its sign does not matter; ``nx`` becomes an incidence ``asin(nx)`` (inferred).
    area_m2
        Planform area S [m^2].
    lift_slope_per_rad
        Lift-curve slope a [1/rad] (the namelist gives it per degree).
    cl0, cl_max, cl_min
        Lift coefficient at zero angle, maximum and minimum of the linear range [-].
    cd0
        Zero-lift drag coefficient [-].
    k
        Induced-drag factor, ``C_D = C_D0 + k·C_L²`` [-].
    max_load_N
        Structural load limit; above it the trim is excluded [N].
    channel
        0-based control channel of the aileron servo, or None.
    bias1
        Aileron bias [-].
    channel2, bias2
        Optional flap channel (0-based) and bias [-].
    cd_flat_plate
        C_Dfp of the post-stall model [-].
    span_m, chord_m
        Span and mean chord, informative [m].
    """

    name: str
    position_m: Any
    normal: Any
    area_m2: float
    lift_slope_per_rad: float
    cl0: float
    cl_max: float
    cl_min: float
    cd0: float
    k: float
    max_load_N: float
    channel: Optional[int] = None
    bias1: float = 1.0
    channel2: Optional[int] = None
    bias2: float = 0.5
    cd_flat_plate: float = 1.0
    span_m: float = 0.0
    chord_m: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "position_m", _vec3(self.position_m, f"Wing {self.name!r} position_m"))
        object.__setattr__(self, "normal", _unit3(self.normal, f"Wing {self.name!r} normal"))
        _positive(self.area_m2, f"Wing {self.name!r} area_m2")
        _positive(self.lift_slope_per_rad, f"Wing {self.name!r} lift_slope_per_rad")
        _positive(self.max_load_N, f"Wing {self.name!r} max_load_N")
        if not self.cl_min < self.cl0 < self.cl_max:
            raise ValueError(
                f"Wing {self.name!r} needs cl_min < cl0 < cl_max, got {self.cl_min!r}, {self.cl0!r}, {self.cl_max!r}"
            )
        for name in ("channel", "channel2"):
            ch = getattr(self, name)
            if ch is not None and (int(ch) != ch or ch < 0):
                raise ValueError(f"Wing {self.name!r} {name} must be a 0-based index or None, got {ch!r}")


@dataclass(frozen=True)
class Battery:
    """A battery (or a parallel aggregate) at constant nominal voltage (fdm-spec §1.6); field names
    as in the catalog.

    Parameters
    ----------
    name
        Name (informative).
    voltage_V
        Nominal voltage; no sag [V].
    capacity_mAh
        Capacity [mA*h].
    cont_discharge_rate_C
        Continuous discharge rating; I_cont = C_cont·capacity [1/h].
    peak_discharge_rate_C
        Peak discharge rating (informative) [1/h].
    """

    name: str
    voltage_V: float
    capacity_mAh: float
    cont_discharge_rate_C: float
    peak_discharge_rate_C: float = 0.0

    def __post_init__(self):
        _positive(self.voltage_V, f"Battery {self.name!r} voltage_V")
        _positive(self.capacity_mAh, f"Battery {self.name!r} capacity_mAh")
        _positive(self.cont_discharge_rate_C, f"Battery {self.name!r} cont_discharge_rate_C")

    @property
    def continuous_current_A(self) -> float:
        """Continuous current limit C_cont·C [A]."""
        return self.cont_discharge_rate_C * self.capacity_mAh / 1000.0


@dataclass(frozen=True)
class AircraftModel:
    """Everything the flight-dynamics model needs about one aircraft, in SI units.

    Parameters
    ----------
    name
        Design name.
    mass_kg
        Total mass [kg].
    cg_m
        (3,) float, centre of gravity in the body frame [m].
    inertia_kg_m2
        (3, 3) float, inertia tensor about the CG (see :func:`inertia_tensor`) [kg*m^2].
    propellers
        The rotors.
    wings
        The wing segments (may be empty).
    batteries
        At least one battery; propellers refer to them by index.
    drag_areas_m2
        (3,) float, (X_fuseuu, Y_fusevv, Z_fuseww): Cd·A of the body per body axis [m^2].
    drag_center_m
        (3,) float, point where the body drag acts [m].
    esc_efficiency
        ESC efficiency (default: the settings' value) [-].
    settings
        Constants and tolerances (:class:`FDMSettings`).
    source
        Where the model came from (informative), e.g. the namelist path.
    """

    name: str
    mass_kg: float
    cg_m: Any
    inertia_kg_m2: Any
    propellers: Sequence[Propeller]
    wings: Sequence[Wing] = ()
    batteries: Sequence[Battery] = ()
    drag_areas_m2: Any = (0.0, 0.0, 0.0)
    drag_center_m: Any = None
    esc_efficiency: Optional[float] = None
    settings: FDMSettings = DEFAULT_SETTINGS
    source: str = ""
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        _positive(self.mass_kg, "AircraftModel.mass_kg")
        setter = object.__setattr__
        setter(self, "cg_m", _vec3(self.cg_m, "AircraftModel.cg_m"))
        inertia = np.array(self.inertia_kg_m2, dtype=np.float64)
        if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
            raise ValueError(f"AircraftModel.inertia_kg_m2 must be a finite (3, 3) tensor, got shape {inertia.shape!r}")
        if not np.allclose(inertia, inertia.T, rtol=0, atol=1e-12 * max(1.0, np.abs(inertia).max())):
            raise ValueError("AircraftModel.inertia_kg_m2 must be symmetric")
        if abs(det3(inertia)) <= 0:
            raise ValueError("AircraftModel.inertia_kg_m2 must be invertible")
        inertia.setflags(write=False)
        setter(self, "inertia_kg_m2", inertia)
        setter(self, "propellers", tuple(self.propellers))
        setter(self, "wings", tuple(self.wings))
        setter(self, "batteries", tuple(self.batteries))
        if not self.propellers:
            raise ValueError("AircraftModel needs at least one propeller")
        if not self.batteries:
            raise ValueError("AircraftModel needs at least one battery")
        areas = _vec3(self.drag_areas_m2, "AircraftModel.drag_areas_m2")
        if np.any(areas < 0):
            raise ValueError(f"AircraftModel.drag_areas_m2 must be non-negative, got {self.drag_areas_m2!r}")
        setter(self, "drag_areas_m2", areas)
        center = self.cg_m if self.drag_center_m is None else self.drag_center_m
        setter(self, "drag_center_m", _vec3(center, "AircraftModel.drag_center_m"))
        eta = self.settings.esc_efficiency if self.esc_efficiency is None else float(self.esc_efficiency)
        if not 0 < eta <= 1:
            raise ValueError(f"AircraftModel.esc_efficiency must be in (0, 1], got {eta!r}")
        setter(self, "esc_efficiency", eta)
        for p in self.propellers:
            if p.battery >= len(self.batteries):
                raise ValueError(
                    f"Propeller {p.name!r} uses battery index {p.battery} but the model has "
                    f"{len(self.batteries)} batteries"
                )

    # ------------------------------------------------------------------ derived
    @property
    def n_controls(self) -> int:
        """Number of control channels: one past the highest channel index used [-]."""
        chans = [p.channel for p in self.propellers]
        for w in self.wings:
            chans += [c for c in (w.channel, w.channel2) if c is not None]
        return max(chans) + 1

    @property
    def weight_N(self) -> float:
        """m·g with the FDM's g = 9.80 [N]."""
        return self.mass_kg * self.settings.gravity

    def with_changes(self, **changes) -> "AircraftModel":
        """Return a copy with some fields replaced (e.g. ``mass_kg``, ``drag_areas_m2``)."""
        from dataclasses import fields

        kwargs = {f.name: getattr(self, f.name) for f in fields(self) if f.init}
        kwargs.update(changes)
        return AircraftModel(**kwargs)
