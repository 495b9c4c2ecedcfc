"""Battery-driven fuselage sizing: the post-processing step the released AircraftVerse trees show.

The raw generator draws the fuselage from broad distributions (spec §2.7), but every released
``design_tree.json`` carries fuselage values that follow from the battery's dimensions alone (and
a name suffix ``_s`` / ``_dw`` for single / dual battery). The step is not in the public code; the
rules below were reverse-engineered from the example designs (spec §2.7, "Dataset ≠ raw
generator") and reproduce the fuselage fields of all seven reference designs bit for bit.

With the battery's LENGTH ``L``, WIDTH ``W`` and THICKNESS ``T`` (corpus values) [mm]:

* ``length = max(L, 84)``; ``batteryX`` (``battery1X``, ``battery2X``) and every sensor ``…X`` are
  ``(L - length) / 2`` (0 unless the battery is shorter than 84 mm);
* ``vertDiameter = 1.5 W``; ``floorHeight = vertDiameter / 6``;
* single battery: ``batteryY = 6``, ``autoPilotY = 29 + T/2``, ``gpsY = -(25 + T/2)``;
* dual battery: ``battery1Y = 5.5 - T/2``, ``battery2Y = 7.5 + T/2`` (2 mm gap, centred at 6.5),
  ``autoPilotY = battery2Y + T/2 + 22.5``, ``gpsY = battery1Y - T/2 - 31.5``;
* both: ``varioY = autoPilotY + 32.15``, ``voltageY = autoPilotY + 53.8``,
  ``currentY = gpsY - 40.15``, ``rpmY = gpsY - 60.3``;
* ``horzDiameter = 30 + 3 |rpmY|``, evaluated as ``285.9 + 1.5 T`` (single) / ``288.9 + 3 T`` (dual):
  the same number, but this order of floating-point operations is the one that matches the
  released values exactly (``30 + 3 * 128.3`` gives 414.90000000000003, the data has 414.9).

All values are in mm, as in the tree files.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .nodes import (
    FUSELAGE_SENSOR_FIELDS,
    DesignTree,
    DualBatteryFuselage,
    DualBatteryFuselageWithComponents,
    FuselageWithComponents,
    SingleBatteryFuselage,
    SingleBatteryFuselageWithComponents,
)

__all__ = ["SIZING_RULES", "FuselageSizingRules", "battery_dimensions_mm", "size_fuselage", "size_tree", "sized_name"]

_SENSORS = tuple(name for name, _ in FUSELAGE_SENSOR_FIELDS)


@dataclass(frozen=True)
class FuselageSizingRules:
    """The constants of the sizing rules (module docstring) [mm, or - for factors]."""

    min_length: float = 84.0
    vert_per_width: float = 1.5
    floor_fraction: float = 6.0  # floorHeight = vertDiameter / floor_fraction
    single_battery_y: float = 6.0
    single_autopilot_y: float = 29.0
    single_gps_y: float = 25.0
    dual_battery1_y: float = 5.5
    dual_battery2_y: float = 7.5
    dual_autopilot_gap: float = 22.5
    dual_gps_gap: float = 31.5
    vario_from_autopilot: float = 32.15
    voltage_from_autopilot: float = 53.8
    current_from_gps: float = 40.15
    rpm_from_gps: float = 60.3
    horz_base: float = 30.0
    horz_per_rpm: float = 3.0


#: the rules that reproduce the released dataset
SIZING_RULES = FuselageSizingRules()


def battery_dimensions_mm(battery) -> tuple[float, float, float]:
    """``(LENGTH, WIDTH, THICKNESS)`` [mm] of a catalog battery record.

    Uses the corpus values (``battery.raw``) when the record has them, so the sizing sees the
    exact numbers the original used; otherwise converts ``length_m`` etc. from SI.
    """
    raw = getattr(battery, "raw", None)
    if raw is not None and all(k in raw for k in ("LENGTH", "WIDTH", "THICKNESS")):
        return float(raw["LENGTH"]), float(raw["WIDTH"]), float(raw["THICKNESS"])
    return (
        round(battery.length_m * 1000.0, 9),
        round(battery.width_m * 1000.0, 9),
        round(battery.thickness_m * 1000.0, 9),
    )


def size_fuselage(
    fwc: FuselageWithComponents,
    length_mm: float,
    width_mm: float,
    thickness_mm: float,
    rules: FuselageSizingRules = SIZING_RULES,
) -> FuselageWithComponents:
    """Return ``fwc`` with its fuselage sized to the battery (module docstring).

    Parameters
    ----------
    fwc
        A single- or dual-battery fuselage group; its battery type is kept.
    length_mm, width_mm, thickness_mm
        The battery's LENGTH, WIDTH and THICKNESS [mm] (see :func:`battery_dimensions_mm`).
    rules
        The constants; the default reproduces the released dataset.

    Returns
    -------
    A new fuselage group of the same type; every fuselage field is replaced.

    Raises
    ------
    TypeError
        If ``fwc`` is not one of the two fuselage-with-components types.
    """
    r = rules
    L, W, T = float(length_mm), float(width_mm), float(thickness_mm)
    length = max(L, r.min_length)
    x = (L - length) / 2
    vert = r.vert_per_width * W
    values = {"length": length, "vertDiameter": vert, "floorHeight": vert / r.floor_fraction}
    if isinstance(fwc, SingleBatteryFuselageWithComponents):
        autopilot = r.single_autopilot_y + T / 2
        gps = -(r.single_gps_y + T / 2)
        values.update(batteryX=x, batteryY=r.single_battery_y)
        # = horz_base + horz_per_rpm * |rpmY|, in the operation order of the released data
        horz = (r.horz_base + r.horz_per_rpm * (r.single_gps_y + r.rpm_from_gps)) + (r.horz_per_rpm / 2) * T
        cls = SingleBatteryFuselage
    elif isinstance(fwc, DualBatteryFuselageWithComponents):
        b1 = r.dual_battery1_y - T / 2
        b2 = r.dual_battery2_y + T / 2
        autopilot = b2 + T / 2 + r.dual_autopilot_gap
        gps = b1 - T / 2 - r.dual_gps_gap
        values.update(battery1X=x, battery1Y=b1, battery2X=x, battery2Y=b2)
        offset = r.dual_gps_gap + r.rpm_from_gps - r.dual_battery1_y
        horz = (r.horz_base + r.horz_per_rpm * offset) + r.horz_per_rpm * T
        cls = DualBatteryFuselage
    else:
        raise TypeError(f"size_fuselage needs a fuselage-with-components node, got {type(fwc).__name__!r}")
    values.update(
        autoPilotY=autopilot,
        varioY=autopilot + r.vario_from_autopilot,
        voltageY=autopilot + r.voltage_from_autopilot,
        gpsY=gps,
        currentY=gps - r.current_from_gps,
        rpmY=gps - r.rpm_from_gps,
        horzDiameter=horz,
    )
    for s in _SENSORS:
        values[f"{s}X"] = x
    fuselage = cls(**{f.name: values[f.name] for f in cls.FIELDS})
    return replace(fwc, fuselage=fuselage)


def sized_name(name: str, fwc: FuselageWithComponents) -> str:
    """``name`` with the released data's sizing suffix: ``_s`` (single) or ``_dw`` (dual battery)."""
    return name + ("_dw" if isinstance(fwc, DualBatteryFuselageWithComponents) else "_s")


def size_tree(tree: DesignTree, catalog, *, rules: FuselageSizingRules = SIZING_RULES,
              mark_name: bool = False) -> DesignTree:
    """Apply :func:`size_fuselage` to a whole design, looking the battery up in ``catalog``.

    Parameters
    ----------
    tree
        The design.
    catalog
        A :class:`~aircraftverse.catalog.Catalog` (anything with ``batteries[name]`` works).
    rules
        The sizing constants.
    mark_name
        Append ``_s`` / ``_dw`` to the name as the released data does (default False).

    Raises
    ------
    aircraftverse.errors.CatalogError
        If the battery type is not in the catalog.
    """
    fwc = tree.fuselageWithComponents
    dims = battery_dimensions_mm(catalog.batteries[fwc.battery.batteryType])
    sized = size_fuselage(fwc, *dims, rules=rules)
    name = sized_name(tree.name, sized) if mark_name else tree.name
    return replace(tree, name=name, fuselageWithComponents=sized)
