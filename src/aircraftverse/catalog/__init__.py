"""The component catalog: motors, batteries, propellers (with PER3 tables), airfoils, structural parts.

Everything is loaded from the two committed files in ``catalog/data/`` (built from the public
AircraftVerse/SwRI/APC figures by ``tools/build_catalog.py``; see ``docs/catalog.md``)::

    >>> from aircraftverse.catalog import Catalog
    >>> cat = Catalog.load()
    >>> len(cat.motors), len(cat.batteries), len(cat.propellers), len(cat.airfoils)
    (146, 56, 348, 68)
    >>> prop = cat.propellers["apc_propellers_18x8"]
    >>> round(prop.diameter_m, 4)
    0.4572
    >>> 0.0 < prop.table.ct_at(0.3, 600.0) < 0.1
    True

Units are SI (m, kg, A, V, W, Ω, rad/s) unless a field's name says otherwise.
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CatalogError
from .collection import Collection, UnknownComponentError
from .propeller_table import (
    FDM_CP_SCALE,
    FDM_CT_SCALE,
    BilinearCoefficients,
    PropellerTable,
    TableCell,
    read_per3,
    read_per3_blocks,
    table_from_blocks,
)
from .records import (
    Airfoil,
    Battery,
    BatteryController,
    CadComponent,
    Cargo,
    CargoCase,
    Flange,
    FrozenMap,
    Fuselage,
    Hub,
    Motor,
    Orient,
    ParameterSpec,
    Part,
    Propeller,
    PropMotorPair,
    Sensor,
    Servo,
    Tube,
    WingPart,
)

__all__ = [
    "DATA_DIR",
    "FDM_CP_SCALE",
    "FDM_CT_SCALE",
    "FUSELAGE_SENSOR_ORDER",
    "SCHEMA_VERSION",
    "Airfoil",
    "Battery",
    "BatteryController",
    "BilinearCoefficients",
    "CadComponent",
    "Cargo",
    "CargoCase",
    "Catalog",
    "Collection",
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
    "PropellerTable",
    "Sensor",
    "Servo",
    "TableCell",
    "Tube",
    "UnknownComponentError",
    "WingPart",
    "load_catalog",
    "read_per3",
    "read_per3_blocks",
    "table_from_blocks",
]

#: Folder of the committed catalog files.
DATA_DIR = Path(__file__).resolve().parent / "data"
#: Catalog file format version this code reads.
SCHEMA_VERSION = 1
_JSON_NAME = "catalog.json"
#: The order in which the compiler mounts the six sensors on FloorConnector3…8
#: (aircraftverse-spec §3.3): RpmTemp, Autopilot, Current, Voltage, GPS, Variometer.
FUSELAGE_SENSOR_ORDER = ("RpmTemp", "Autopilot", "Current", "Voltage", "GPS", "Variometer")

_PART_TYPES = {
    "tubes": ("tube", Tube),
    "flanges": ("flange", Flange),
    "hubs": ("hub", Hub),
    "fuselages": ("fuselage", Fuselage),
    "sensors": ("sensor", Sensor),
    "servos": ("servo", Servo),
    "cargo_cases": ("cargo case", CargoCase),
    "cargos": ("cargo", Cargo),
    "battery_controllers": ("battery controller", BatteryController),
    "orients": ("orient", Orient),
    "wings": ("wing", WingPart),
}


class _TableStore:
    """The propeller tables of ``propeller_tables.npz``: read on first use, tables built lazily."""

    def __init__(self, path: Path):
        self._path = path
        self._arrays = None
        self._lock = threading.Lock()

    def _load(self) -> dict:
        """Read the NPZ arrays once."""
        with self._lock:
            if self._arrays is None:
                try:
                    with np.load(self._path, allow_pickle=False) as z:
                        self._arrays = {k: z[k] for k in z.files}
                except (OSError, ValueError) as err:
                    raise CatalogError(f"cannot read propeller tables: {err}", file=str(self._path)) from err
        return self._arrays

    def table(self, index: int, name: str) -> PropellerTable:
        """Build the :class:`PropellerTable` of propeller number ``index`` (checked by ``name``)."""
        a = self._load()
        if str(a["names"][index]) != name:
            raise CatalogError(
                f"propeller table {index} is {a['names'][index]!r}, expected {name!r}; "
                "rebuild the catalog (make catalog)",
                file=str(self._path),
            )
        scale = a["scale"]
        b0, b1 = int(a["prop_block_start"][index]), int(a["prop_block_start"][index + 1])
        starts = a["block_start"]
        blocks = []
        for b in range(b0, b1):
            rows = a["rows"][starts[b] : starts[b + 1]] / scale
            blocks.append((float(a["rpm"][b]), rows))
        return table_from_blocks(blocks)


def _frozen_params(params: dict) -> FrozenMap:
    """``{name: [assigned, minimum, maximum]}`` → FrozenMap of :class:`ParameterSpec`."""
    return FrozenMap((k, ParameterSpec(*v)) for k, v in params.items())


def _part(cls, rec: dict):
    """Build a part record of class ``cls`` from its JSON dict."""
    rec = dict(rec)
    rec["connectors"] = tuple(rec["connectors"])
    rec["parameters"] = _frozen_params(rec["parameters"])
    rec["properties"] = FrozenMap(rec["properties"])
    rec["cad_connectors"] = FrozenMap(rec["cad_connectors"])
    return cls(**rec)


def _component(cls, rec: dict, **extra):
    """Build a Motor/Battery/Propeller record from its JSON dict."""
    rec = dict(rec)
    rec["raw"] = FrozenMap(rec["raw"])
    rec["properties"] = FrozenMap(rec["properties"])
    rec.update(extra)
    return cls(**rec)


@dataclass(frozen=True, eq=False)
class Catalog:
    """All catalog collections; build it with :meth:`Catalog.load`.

    Attributes
    ----------
    motors, batteries, propellers
        :class:`Collection` of :class:`Motor`, :class:`Battery`, :class:`Propeller`, in the
        AircraftVerse corpus order (146, 56, 348 records).
    airfoils
        :class:`Collection` of :class:`Airfoil` keyed by 4-digit profile, e.g. ``"0012"`` (68).
    servos
        :class:`Collection` of :class:`Servo` (27), in ``components_v2.json`` order.
    sensors
        :class:`Collection` of :class:`Sensor` (6), keyed ``RpmTemp``, ``Autopilot``, …
        (file order; see :data:`FUSELAGE_SENSOR_ORDER` for the mounting order).
    tubes, flanges, hubs, fuselages, wings
        Structural parts (:class:`Tube`, :class:`Flange`, :class:`Hub`, :class:`Fuselage`,
        :class:`WingPart`) keyed by model name, e.g. ``"0394OD_para_tube"``.
    cargo_cases, cargos, battery_controllers, orients
        The single-choice auxiliary parts (one record each).
    cad_components
        :class:`Collection` of :class:`CadComponent` by component type (``components_v2.json``
        with ``Wing_horiz_hole`` added to ``Wing``).
    prop_motor_pairs
        The 906 :class:`PropMotorPair` of ``prop_motor_pairing.csv``, in file order.
    wing_types
        ``("Wing_vert_hole", "Wing_horiz_hole")``.
    servo_names
        The 27 servo names, in ``components_v2.json`` order.
    notes
        Discrepancies between the sources that the builder found (strings).
    sources
        SHA-256 of each source file the catalog was built from.
    """

    motors: Collection
    batteries: Collection
    propellers: Collection
    airfoils: Collection
    servos: Collection
    sensors: Collection
    tubes: Collection
    flanges: Collection
    hubs: Collection
    fuselages: Collection
    wings: Collection
    cargo_cases: Collection
    cargos: Collection
    battery_controllers: Collection
    orients: Collection
    cad_components: Collection
    prop_motor_pairs: tuple
    wing_types: tuple
    servo_names: tuple
    notes: tuple
    sources: FrozenMap
    data_dir: Path

    # --------------------------------------------------------------- loading
    @classmethod
    def load(cls, data_dir: str | Path | None = None) -> "Catalog":
        """Load the catalog (cached: the same folder gives the same object).

        Parameters
        ----------
        data_dir
            Folder with ``catalog.json`` and ``propeller_tables.npz``; default :data:`DATA_DIR`
            (the committed files).

        Returns
        -------
        Catalog
            Propeller tables are read on first use of ``Propeller.table``.

        Raises
        ------
        CatalogError
            If the files are missing, malformed or of another schema version.
        """
        return load_catalog(data_dir)

    @classmethod
    def _from_files(cls, data_dir: Path) -> "Catalog":
        """Read ``catalog.json`` and wire the lazy table store (uncached)."""
        path = data_dir / _JSON_NAME
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except OSError as err:
            raise CatalogError(
                f"cannot read the catalog: {err.strerror or err} (rebuild with `make catalog`)",
                file=str(path),
            ) from err
        except json.JSONDecodeError as err:
            raise CatalogError(f"malformed catalog JSON: {err}", file=str(path)) from err
        if doc.get("format") != "aircraftverse-catalog" or doc.get("schema_version") != SCHEMA_VERSION:
            raise CatalogError(
                f"catalog format {doc.get('format')!r} version {doc.get('schema_version')!r}, "
                f"expected 'aircraftverse-catalog' version {SCHEMA_VERSION}; rebuild with `make catalog`",
                file=str(path),
            )
        try:
            return cls._from_doc(doc, data_dir)
        except (KeyError, TypeError, ValueError) as err:
            raise CatalogError(f"malformed catalog record: {err!r}", file=str(path)) from err

    @classmethod
    def _from_doc(cls, doc: dict, data_dir: Path) -> "Catalog":
        """Turn the parsed JSON document into record collections."""
        store = _TableStore(data_dir / doc["table_file"])

        def prop(rec):
            index = rec.pop("table_index")
            name = rec["name"]
            return _component(Propeller, rec, table_source=lambda: store.table(index, name))

        parts = {
            key: Collection(kind, ((r["name"], _part(rtype, r)) for r in doc[key]))
            for key, (kind, rtype) in _PART_TYPES.items()
        }
        return cls(
            motors=Collection("motor", ((r["name"], _component(Motor, r)) for r in doc["motors"])),
            batteries=Collection(
                "battery", ((r["name"], _component(Battery, r)) for r in doc["batteries"])
            ),
            propellers=Collection("propeller", ((r["name"], prop(r)) for r in doc["propellers"])),
            airfoils=Collection(
                "airfoil",
                ((r["profile"], Airfoil(**{**r, "raw": FrozenMap(r["raw"])})) for r in doc["airfoils"]),
            ),
            cad_components=Collection(
                "component type",
                (
                    (
                        r["component_type"],
                        CadComponent(
                            r["component_type"],
                            tuple(r["choices"]),
                            tuple(r["connectors"]),
                            tuple(r["params"]),
                        ),
                    )
                    for r in doc["cad_components"]
                ),
            ),
            prop_motor_pairs=tuple(PropMotorPair(p, m, int(i)) for p, m, i in doc["prop_motor_pairs"]),
            wing_types=tuple(doc["wing_types"]),
            servo_names=tuple(doc["servo_names"]),
            notes=tuple(doc.get("notes", ())),
            sources=FrozenMap(doc.get("sources", {})),
            data_dir=data_dir,
            **parts,
        )

    # --------------------------------------------------------------- the parts UAV2 uses
    @property
    def tube(self) -> Tube:
        """The ``0394OD_para_tube`` every UAV2 arm uses (OD 10.0076 mm, ID 7.3152 mm)."""
        return self.tubes["0394OD_para_tube"]

    @property
    def flange(self) -> Flange:
        """The ``0394_para_flange`` every UAV2 motor mount uses (box 40.64 mm)."""
        return self.flanges["0394_para_flange"]

    def hub(self, n_connectors: int) -> Hub:
        """The ``0394od_para_hub_N`` hub with N = ``n_connectors`` side connectors (2…6).

        Parameters
        ----------
        n_connectors
            Number of side connectors N [-].

        Returns
        -------
        Hub
            The ``Para_Hub_N`` part.
        """
        return self.hubs[f"0394od_para_hub_{n_connectors}"]

    @property
    def fuselage(self) -> Fuselage:
        """The ``capsule_fuselage`` shell (wall 3 mm)."""
        return self.fuselages["capsule_fuselage"]

    @property
    def cargo(self) -> Cargo:
        """The 0.5 kg cargo every design carries."""
        return self.cargos["Cargo"]

    @property
    def cargo_case(self) -> CargoCase:
        """The cargo case (0.1 kg, 250 × 250 × 125 mm)."""
        return self.cargo_cases["CargoCase"]

    @property
    def battery_controller(self) -> BatteryController:
        """The battery controller part."""
        return self.battery_controllers["BatteryController"]

    @property
    def orient(self) -> Orient:
        """The ``Orient`` pseudo-part."""
        return self.orients["Orient"]

    def fuselage_sensors(self) -> tuple:
        """The six sensors in mounting order (:data:`FUSELAGE_SENSOR_ORDER`)."""
        return tuple(self.sensors[n] for n in FUSELAGE_SENSOR_ORDER)

    def __repr__(self) -> str:
        return (
            f"<Catalog {len(self.motors)} motors, {len(self.batteries)} batteries, "
            f"{len(self.propellers)} propellers, {len(self.airfoils)} airfoils from {self.data_dir}>"
        )


_CACHE: dict = {}
_CACHE_LOCK = threading.Lock()


def load_catalog(data_dir: str | Path | None = None) -> Catalog:
    """Load (once per folder) and return the :class:`Catalog`; see :meth:`Catalog.load`.

    Parameters
    ----------
    data_dir
        Folder with the catalog files; default :data:`DATA_DIR`.

    Returns
    -------
    Catalog
        The cached catalog of that folder.
    """
    folder = DATA_DIR if data_dir is None else Path(data_dir).resolve()
    with _CACHE_LOCK:
        cat = _CACHE.get(folder)
        if cat is None:
            cat = Catalog._from_files(folder)
            _CACHE[folder] = cat
    return cat
