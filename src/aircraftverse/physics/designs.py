"""Building an :class:`~aircraftverse.physics.model.AircraftModel` from an AircraftVerse design.

The geometry stage places every part (:func:`aircraftverse.geometry.placement.place`) and gives
the propulsors (thrust point, motor→propeller axis, ``Direction``, ``Prop_type``) and wings; the
catalog gives the motor, propeller, battery and airfoil data. This module turns those into the
FDM's inputs exactly as the SwRI driver did (fdm-spec §1.4–1.6, §4):

* thrust axis ``n = axis·Direction·Prop_type``, spin = ``Direction``, I_r = m_prop·D²/12;
* one control channel per motor in netlist order, then one per wing (the AircraftVerse
  ``ControlChannelAuto``);
* several batteries: mean voltage, and the capacity of **one** battery (the driver's parallel
  aggregate would add them, but AircraftVerse design_3 and design_12, both with two packs, match
  their reference flight times only with a single pack's capacity; fdm-spec §1.6 caveat);
* wings: S = mean chord × span, C_L0 = −a·AoA_L0, C_Lmax = −C_Lmin = CL_Max, C_D0 = CD_Min,
  k from AR and taper, max load = ``LOAD``.

Mass, CG and inertia come from the geometry stage's mass properties unless given (e.g. the
reference ``Mass`` of a dataset design). Body drag areas and centre come from ``drag_areas_m2`` when
given, else from the geometry stage's SwRI primitive drag model
(:func:`aircraftverse.geometry.drag.drag_areas`, as the dataset pipeline uses);
:func:`fit_drag_areas` fits X and Z to a reference ``trims.npy`` for validation.

Entry points: :func:`model_from_assembly` (a placed design: what the pipeline has),
:func:`model_from_netlist` (a netlist plus the already-read :class:`ReferenceValues` of an
AircraftVerse folder). Reading a design folder is the edge's job:
:func:`aircraftverse.pipeline.reference.design_model` reads the design, ``output.json`` and
``trims.npy``, then calls :func:`model_from_netlist`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .. import _libm as libm
from .._linalg import solve_least_squares, unit
from ..errors import PhysicsError
from .constants import DEFAULT_SETTINGS, MM
from .model import AircraftModel, Battery, Motor, Propeller, Wing, wing_induced_drag_factor
from .outputs import INTERFERENCES, MASS

__all__ = ["battery_voltage_V", "model_from_assembly", "model_from_netlist", "motor_model", "ReferenceValues",
           "DesignModel", "fit_drag_areas", "propeller_models", "thrust_axis",
           "wing_models"]

logger = logging.getLogger(__name__)
logger.addHandler(logging.NullHandler())


def motor_model(rec) -> Motor:
    """The FDM's :class:`Motor` of a catalog motor record."""
    return Motor(
        name=rec.name,
        kv_rpm_per_V=rec.kv_rpm_per_V,
        kt_Nm_per_A=rec.kt_Nm_per_A,
        resistance_ohm=rec.resistance_ohm,
        idle_current_A=rec.idle_current_A,
        max_current_A=rec.max_current_A,
        max_power_W=rec.max_power_W,
    )


def fit_drag_areas(trims, mass_kg: float, *, rho: float = DEFAULT_SETTINGS.air_density) -> Optional[np.ndarray]:
    """Fit (X_fuseuu, Z_fuseww) [m²] to the drag column of a reference ``trims.npy``.

    Uses ``drag² = (½ρ)²·(X²·U⁴ + Z²·W⁴)`` with U = V·cosθ, W = V·sinθ on every non-zero row with
    V > 0 (exact for wingless designs in straight flight, fdm-spec §1.3). Y is set equal to X.

    Returns
    -------
    (3,) float or None
        The drag areas, or None with fewer than two usable rows.
    """
    t = np.asarray(trims, dtype=float)
    rows = [i for i in range(1, t.shape[0]) if np.any(t[i]) and t[i, 6] > 0]
    if len(rows) < 2:
        return None
    v = np.array(rows, dtype=float)
    th = np.radians(t[rows, 2])
    u4 = libm.power(v * np.cos(th), 4)
    w4 = libm.power(v * np.sin(th), 4)
    a = (0.5 * rho) ** 2 * np.stack([u4, w4], axis=1)
    sol = solve_least_squares(a, t[rows, 6] ** 2)
    x, z = np.sqrt(np.clip(sol, 0.0, None))
    return np.array([x, x, z])


def model_from_assembly(
    asm,
    netlist,
    catalog,
    *,
    mass_kg: Optional[float] = None,
    cg_m=None,
    inertia_kg_m2=None,
    drag_areas_m2=None,
    drag_center_m=None,
    settings=DEFAULT_SETTINGS,
    source: str = "",
) -> AircraftModel:
    """Build the FDM model of a placed AircraftVerse design.

    Parameters
    ----------
    asm
        :class:`aircraftverse.geometry.assembly.Assembly` (propulsors, wings, parts).
    netlist
        The design's :class:`aircraftverse.design.netlist.Netlist` (batteries).
    catalog
        :class:`aircraftverse.catalog.Catalog`.
    mass_kg, cg_m, inertia_kg_m2
        Mass properties; by default the geometry stage's
        :func:`aircraftverse.geometry.massprops.mass_properties`. When only ``mass_kg`` is given
        the computed inertia is scaled by the mass ratio [kg, m, kg·m²].
    drag_areas_m2, drag_center_m
        Body drag areas and centre; default the geometry stage's SwRI drag model
        (:func:`aircraftverse.geometry.drag.drag_areas`) [m², m].
    settings
        :class:`~aircraftverse.physics.constants.FDMSettings`.
    source
        Provenance string.

    Raises
    ------
    PhysicsError
        A design without propellers or batteries, or a component missing from the catalog.
    """
    if not asm.propulsors:
        raise PhysicsError("design has no propellers; nothing can fly", file=source or None)
    try:
        if mass_kg is None or cg_m is None or inertia_kg_m2 is None:
            from ..geometry.massprops import mass_properties

            mp = mass_properties(asm)
            scale = 1.0 if mass_kg is None else float(mass_kg) / mp.mass_kg
            mass_kg = mp.mass_kg if mass_kg is None else float(mass_kg)
            cg_m = mp.cg_m if cg_m is None else cg_m
            inertia_kg_m2 = mp.inertia_kg_m2 * scale if inertia_kg_m2 is None else inertia_kg_m2
        if drag_areas_m2 is None:
            from ..geometry.drag import drag_areas

            d = drag_areas(asm)
            drag_areas_m2 = (d.X_fuseuu, d.Y_fusevv, d.Z_fuseww)
            drag_center_m = d.center_m if drag_center_m is None else drag_center_m
        battery = _battery(netlist, catalog, source)
        props = propeller_models(asm, catalog)
        return AircraftModel(
            name=str(asm.name),
            mass_kg=float(mass_kg),
            cg_m=np.asarray(cg_m, dtype=float),
            inertia_kg_m2=np.asarray(inertia_kg_m2, dtype=float),
            propellers=props,
            wings=wing_models(asm, catalog, first_channel=len(props)),
            batteries=[battery],
            drag_areas_m2=np.asarray(drag_areas_m2, dtype=float),
            drag_center_m=None if drag_center_m is None else np.asarray(drag_center_m, dtype=float),
            settings=settings,
            source=source,
        )
    except KeyError as err:
        raise PhysicsError(f"component {err.args[0]!r} is not in the catalog", file=source or None) from None
    except ValueError as err:
        raise PhysicsError(f"cannot build the flight model: {err}", file=source or None) from None


def battery_voltage_V(netlist, catalog) -> float:
    """The mean voltage of a netlist's battery packs [V] (0 without one): the voltage the model's rotors see."""
    volts = [catalog.batteries[c.choice].voltage_V for c in netlist.components if c.type == "Battery"]
    return float(np.mean(volts)) if volts else 0.0


def _battery(netlist, catalog, source: str) -> Battery:
    """The batteries of the netlist as one: mean voltage, one pack's capacity (module docstring)."""
    batts = [c for c in netlist.components if c.type == "Battery"]
    if not batts:
        raise PhysicsError("design has no battery", file=source or None)
    recs = [catalog.batteries[b.choice] for b in batts]
    return Battery(
        name="+".join(r.name for r in recs),
        voltage_V=battery_voltage_V(netlist, catalog),
        capacity_mAh=float(recs[0].capacity_mAh),
        cont_discharge_rate_C=float(recs[0].cont_discharge_rate_C),
        peak_discharge_rate_C=float(recs[0].peak_discharge_rate_C),
    )


def thrust_axis(propulsor) -> np.ndarray:
    """A placed propulsor's unit thrust direction in the CAD frame: ``axis·Direction·Prop_type`` (fdm-spec §1.5)."""
    return unit(np.asarray(propulsor.thrust_axis, dtype=float) * propulsor.direction * propulsor.prop_type)


def propeller_models(asm, catalog) -> list:
    """One :class:`Propeller` per propulsor, channel k for the k-th (netlist order)."""
    props = []
    for k, pu in enumerate(asm.propulsors):
        prec = catalog.propellers[pu.propeller_choice]
        mrec = catalog.motors[pu.motor_choice]
        d_m = prec.diameter_m
        props.append(
            Propeller(
                name=pu.propeller,
                position_m=np.asarray(pu.position_mm, dtype=float) * MM,
                axis=thrust_axis(pu),
                spin=1 if pu.direction >= 0 else -1,
                diameter_m=d_m,
                table=prec.table,
                motor=motor_model(mrec),
                channel=k,
                battery=0,
                rotor_inertia_kg_m2=prec.mass_kg * d_m**2 / 12.0,
                table_name=str(prec.performance_file),
            )
        )
    return props


def wing_models(asm, catalog, *, first_channel: int = 0) -> list:
    """One :class:`Wing` per wing of the assembly, channels after the propellers'."""
    wings = []
    for i, w in enumerate(asm.wings):
        foil = catalog.airfoils[w.naca]
        span = w.span_mm * MM
        c1, c2 = w.chord1_mm * MM, w.chord2_mm * MM
        area = 0.5 * (c1 + c2) * span
        a_deg = foil.cl_alpha_per_deg
        wings.append(
            Wing(
                name=w.name,
                position_m=np.asarray(w.position_mm, dtype=float) * MM,
                normal=np.asarray(w.normal, dtype=float),
                area_m2=area,
                lift_slope_per_rad=a_deg * 180.0 / np.pi,
                cl0=-a_deg * foil.alpha_zero_lift_deg,
                cl_max=foil.cl_max,
                cl_min=-foil.cl_max,
                cd0=foil.cd_min,
                k=wing_induced_drag_factor(span, area, min(c1, c2) / max(c1, c2)),
                max_load_N=float(w.load),
                channel=first_channel + i,
                span_m=span,
                chord_m=0.5 * (c1 + c2),
            )
        )
    return wings


@dataclass(frozen=True)
class ReferenceValues:
    """What an AircraftVerse design folder says about the design, already read from its files.

    Attributes
    ----------
    output
        The reference ``output.json`` (a dict), or None.
    trims
        The reference ``trims.npy``, (51, 12) float, or None.
    """

    output: Optional[dict] = None
    trims: Optional[np.ndarray] = None

    @property
    def mass_kg(self) -> Optional[float]:
        """The reference ``Mass`` (the Creo mass), or None [kg]."""
        mass = self.output.get(MASS) if isinstance(self.output, dict) else None
        return float(mass) if isinstance(mass, (int, float)) else None

    @property
    def interferences(self) -> Optional[int]:
        """The reference ``Interferences`` count, or None [-]."""
        count = self.output.get(INTERFERENCES) if isinstance(self.output, dict) else None
        return count if isinstance(count, int) else None


@dataclass(frozen=True)
class DesignModel:
    """The flight model of an AircraftVerse design and what came with it (:func:`model_from_netlist`).

    Attributes
    ----------
    model
        The :class:`~aircraftverse.physics.model.AircraftModel`.
    interferences
        The interference count: the reference's, else the placed parts' when counted, else None [-].
    reference
        The :class:`ReferenceValues` it was built with.
    """

    model: AircraftModel
    interferences: Optional[int]
    reference: ReferenceValues


def model_from_netlist(netlist, catalog, *, reference: ReferenceValues = ReferenceValues(),
                       use_reference_mass: bool = True, fit_reference_drag: bool = False,
                       count_interferences: bool = False, settings=DEFAULT_SETTINGS, source: str = "") -> DesignModel:
    """Model of a design given as a netlist, with the already-read reference values of its folder.

    Parameters
    ----------
    netlist
        The design's :class:`aircraftverse.design.netlist.Netlist`.
    catalog
        :class:`aircraftverse.catalog.Catalog`.
    reference
        The folder's reference ``output.json`` and ``trims.npy`` (:class:`ReferenceValues`).
    use_reference_mass
        Use the reference ``Mass`` (the Creo mass) when there is one; the geometry stage's inertia
        is scaled to it.
    fit_reference_drag
        When there is a reference ``trims.npy``, use :func:`fit_drag_areas` (validation).
    count_interferences
        Count the interferences of the placed parts when the reference does not give them.
    settings
        :class:`~aircraftverse.physics.constants.FDMSettings`.
    source
        Provenance, also the file named in error messages.

    Raises
    ------
    PhysicsError
        A design without propellers or batteries, or a component missing from the catalog.
    """
    from ..errors import AircraftVerseError
    from ..geometry.placement import place

    try:
        asm = place(netlist, catalog)
    except AircraftVerseError as err:
        raise err.with_file(source) if source else err
    mass = reference.mass_kg if use_reference_mass else None
    count = reference.interferences
    if count_interferences and count is None:
        from ..geometry.interference import interferences as find_interferences

        count = len(find_interferences(asm))
    drag = None
    if fit_reference_drag and reference.trims is not None:
        drag = fit_drag_areas(reference.trims, mass or 1.0, rho=settings.air_density)
    model = model_from_assembly(asm, netlist, catalog, mass_kg=mass, drag_areas_m2=drag, settings=settings,
                                source=source)
    return DesignModel(model, count, reference)
