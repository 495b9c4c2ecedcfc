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
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Optional

import numpy as np

from ..errors import PhysicsError
from .constants import DEFAULT_SETTINGS, MM
from .model import AircraftModel, Battery, Motor, Propeller, Wing, wing_induced_drag_factor

__all__ = ["model_from_assembly", "model_from_design", "fit_drag_areas"]

logger = logging.getLogger(__name__)
logger.addHandler(logging.NullHandler())


def _motor(rec) -> Motor:
    return Motor(
        name=rec.name,
        kv_rpm_per_v=rec.kv_rpm_per_V,
        kt=rec.kt_Nm_per_A,
        resistance_ohm=rec.resistance_ohm,
        idle_current_a=rec.idle_current_A,
        max_current_a=rec.max_current_A,
        max_power_w=rec.max_power_W,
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
    u4 = (v * np.cos(th)) ** 4
    w4 = (v * np.sin(th)) ** 4
    a = (0.5 * rho) ** 2 * np.stack([u4, w4], axis=1)
    sol, *_ = np.linalg.lstsq(a, t[rows, 6] ** 2, rcond=None)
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
            inertia_kg_m2 = mp.inertia_kgm2 * scale if inertia_kg_m2 is None else inertia_kg_m2
        if drag_areas_m2 is None:
            from ..geometry.drag import drag_areas

            d = drag_areas(asm)
            drag_areas_m2 = (d.X_fuseuu, d.Y_fusevv, d.Z_fuseww)
            drag_center_m = d.center_m if drag_center_m is None else drag_center_m
        batts = [c for c in netlist.components if c.type == "Battery"]
        if not batts:
            raise PhysicsError("design has no battery", file=source or None)
        recs = [catalog.batteries[b.choice] for b in batts]
        battery = Battery(
            name="+".join(r.name for r in recs),
            voltage_v=float(np.mean([r.voltage_V for r in recs])),
            capacity_mah=float(recs[0].capacity_mAh),
            c_continuous=float(recs[0].cont_discharge_rate_C),
            c_peak=float(recs[0].peak_discharge_rate_C),
        )
        props = []
        for k, pu in enumerate(asm.propulsors):
            prec = catalog.propellers[pu.propeller_choice]
            mrec = catalog.motors[pu.motor_choice]
            axis = np.asarray(pu.thrust_axis, dtype=float) * pu.direction * pu.prop_type
            d_m = prec.diameter_m
            props.append(
                Propeller(
                    name=pu.propeller,
                    position_m=np.asarray(pu.position_mm, dtype=float) * MM,
                    axis=axis / np.linalg.norm(axis),
                    spin=1 if pu.direction >= 0 else -1,
                    diameter_m=d_m,
                    table=prec.table,
                    motor=_motor(mrec),
                    channel=k,
                    battery=0,
                    rotor_inertia_kg_m2=prec.mass_kg * d_m**2 / 12.0,
                    table_name=str(prec.performance_file),
                )
            )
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
                    max_load_n=float(w.load),
                    channel=len(props) + i,
                    span_m=span,
                    chord_m=0.5 * (c1 + c2),
                )
            )
        return AircraftModel(
            name=str(asm.name),
            mass_kg=float(mass_kg),
            cg_m=np.asarray(cg_m, dtype=float),
            inertia_kg_m2=np.asarray(inertia_kg_m2, dtype=float),
            propellers=props,
            wings=wings,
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


def model_from_design(path, *, catalog=None, use_reference_mass: bool = True, fit_reference_drag: bool = False,
                      settings=DEFAULT_SETTINGS, interferences: bool = False):
    """Model of a design given as a folder (``design_low_level.json`` or ``design_tree.json``) or file.

    Parameters
    ----------
    path
        A design folder, a ``design_low_level.json`` netlist or a ``design_tree.json`` tree.
    catalog
        Catalog (default ``Catalog.load()``).
    use_reference_mass
        When the folder has an AircraftVerse ``output.json``, use its ``Mass`` (the Creo mass).
    fit_reference_drag
        When the folder has a reference ``trims.npy``, use :func:`fit_drag_areas` (validation).
    interferences
        Count the interferences of the placed parts when the folder has no ``output.json`` that
        gives them (else the extras' count is None when unknown).

    Returns
    -------
    (AircraftModel, dict)
        The model and ``{"interferences": int or None, "reference": {...}}`` extras.

    Raises
    ------
    PhysicsError
        The path holds no design.
    """
    from .._io import read_json
    from ..catalog import Catalog
    from ..errors import AircraftVerseError
    from ..design.load import read_netlist
    from ..geometry.placement import place

    path = Path(path)
    folder = path if path.is_dir() else path.parent
    cat = catalog or Catalog.load()
    if not path.exists():
        raise PhysicsError("no such file or folder", file=str(path))
    netlist = read_netlist(path)
    try:
        asm = place(netlist, cat)
    except AircraftVerseError as err:
        raise err.with_file(path)
    extras = {"interferences": None, "reference": {}}
    mass = None
    ref_out = folder / "output.json"
    if ref_out.is_file():
        ref = read_json(ref_out)
        extras["reference"]["output"] = ref
        if use_reference_mass and isinstance(ref, dict) and isinstance(ref.get("Mass"), (int, float)):
            mass = float(ref["Mass"])
        if isinstance(ref, dict) and isinstance(ref.get("Interferences"), int):
            extras["interferences"] = ref["Interferences"]
    if interferences and extras["interferences"] is None:
        from ..geometry.interference import interferences as find_interferences

        extras["interferences"] = len(find_interferences(asm))
    drag = None
    ref_trims = folder / "trims.npy"
    if ref_trims.is_file():
        trims = np.load(ref_trims)
        extras["reference"]["trims"] = trims
        if fit_reference_drag:
            drag = fit_drag_areas(trims, mass or 1.0, rho=settings.air_density)
    model = model_from_assembly(asm, netlist, cat, mass_kg=mass, drag_areas_m2=drag, settings=settings, source=str(path))
    return model, extras
