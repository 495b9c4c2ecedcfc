"""Component dimensions and masses the geometry stage needs, in the corpus' own units (mm, kg).

The geometry stage reads bought-part data through :class:`ComponentSpecs`, a plain mapping
``name -> {ATTRIBUTE: value}`` per category with the AircraftVerse corpus attribute names
(``LENGTH``, ``CAN_DIAMETER``, ``HUB_THICKNESS``, ``WEIGHT`` …; lengths in mm, masses in kg). It can be
built from the project catalog (:meth:`ComponentSpecs.from_catalog`) or straight from the corpus JSON
files (:meth:`ComponentSpecs.from_corpus`). Structural parts with fixed dimensions (tubes, hubs, flanges,
sensors, cargo) are constants of :mod:`aircraftverse.geometry.constants`.
"""

from __future__ import annotations

import json
import weakref
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import GeometryBuildError

MOTOR_KEYS = ("LENGTH", "CAN_DIAMETER", "CAN_LENGTH", "TOTAL_LENGTH", "SHAFT_DIAMETER", "WEIGHT")
PROPELLER_KEYS = ("DIAMETER", "HUB_THICKNESS", "WEIGHT")
BATTERY_KEYS = ("LENGTH", "WIDTH", "THICKNESS", "WEIGHT")
SERVO_KEYS = ("WEIGHT",)


@dataclass
class ComponentSpecs:
    """Bought-part attributes by category: ``motors[name]["LENGTH"]`` [mm], ``["WEIGHT"]`` [kg] …"""

    motors: dict[str, dict[str, float]] = field(default_factory=dict)
    propellers: dict[str, dict[str, float]] = field(default_factory=dict)
    batteries: dict[str, dict[str, float]] = field(default_factory=dict)
    servos: dict[str, dict[str, float]] = field(default_factory=dict)

    def get(self, category: str, name: str) -> dict[str, float]:
        """Attributes of one part; an unknown name raises :class:`GeometryBuildError`."""
        table = getattr(self, category)
        try:
            return table[name]
        except KeyError:
            raise GeometryBuildError(
                f"unknown {category[:-1]} {name!r} (not in the component specs; {len(table)} known)"
            ) from None

    # ------------------------------------------------------------------ constructors

    @classmethod
    def from_corpus(cls, folder) -> "ComponentSpecs":
        """Read ``corpus_dic.json`` (motors, propellers, batteries) and ``corpus_data.json`` (servos)."""
        folder = Path(folder)
        try:
            dic = json.loads((folder / "corpus_dic.json").read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise GeometryBuildError("corpus_dic.json not found", file=str(folder)) from None
        specs = cls(
            motors={k: dict(v) for k, v in dic.get("Motor", {}).items()},
            propellers={k: dict(v) for k, v in dic.get("Propeller", {}).items()},
            batteries={k: dict(v) for k, v in dic.get("Battery", {}).items()},
        )
        data_file = folder / "corpus_data.json"
        if data_file.exists():
            for item in json.loads(data_file.read_text(encoding="utf-8")):
                if item.get("class") == "Servo":
                    props = {}
                    for k, v in item.get("properties", {}).items():
                        try:
                            props[k] = float(v)
                        except (TypeError, ValueError):
                            pass
                    specs.servos[item["model"]] = props
        return specs

    @classmethod
    def from_catalog(cls, catalog) -> "ComponentSpecs":
        """Adapt a project :class:`aircraftverse.catalog.Catalog` (duck-typed, best effort).

        Each catalog entry may be a mapping with the corpus attribute names or an object with
        ``snake_case`` attributes (``length_mm``/``length``, ``weight``/``mass_kg`` …).
        """
        out = cls()
        for cat, keys in (("motors", MOTOR_KEYS), ("propellers", PROPELLER_KEYS),
                          ("batteries", BATTERY_KEYS), ("servos", SERVO_KEYS)):
            table = getattr(catalog, cat, None)
            if table is None:
                continue
            for name, entry in dict(table).items():
                out_entry = {}
                for key in keys:
                    val = _lookup(entry, key)
                    if val is not None:
                        out_entry[key] = float(val)
                getattr(out, cat)[name] = out_entry
        return out


def _lookup(entry, key: str):
    """One corpus attribute (mm / kg) of a catalog record: ``raw`` corpus figures, else SI fields."""
    if isinstance(entry, dict):
        return entry.get(key)
    raw = getattr(entry, "raw", None)
    if raw is not None and key in raw:
        return raw[key]
    if key == "WEIGHT":
        return getattr(entry, "mass_kg", None)
    val = getattr(entry, key.lower() + "_m", None)
    if isinstance(val, (int, float)):
        return float(val) * 1000.0
    return None


def default_specs(catalog=None) -> ComponentSpecs:
    """Specs from ``catalog`` (a :class:`ComponentSpecs`, a catalog object, or None → ``Catalog.load()``)."""
    if isinstance(catalog, ComponentSpecs):
        return catalog
    if catalog is None:
        try:
            from ..catalog import Catalog  # type: ignore[attr-defined]
        except ImportError:
            raise GeometryBuildError(
                "no component catalog available: pass catalog=ComponentSpecs.from_corpus(<corpus folder>)"
            ) from None
        catalog = Catalog.load()
    try:
        specs = _SPECS_OF.get(catalog)
    except TypeError:  # not weak-referenceable: build every time
        return ComponentSpecs.from_catalog(catalog)
    if specs is None:
        specs = _SPECS_OF[catalog] = ComponentSpecs.from_catalog(catalog)
    return specs


#: the specs of each catalog object, built once (a catalog is immutable once loaded)
_SPECS_OF: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
