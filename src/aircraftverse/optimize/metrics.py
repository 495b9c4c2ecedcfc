"""What the search measures of an evaluated design: a typed record and the registry of metric names.

A :class:`DesignMetrics` is built from a design's stored record (``records/design_<k>.json``,
the same JSON whether the design was just evaluated or is read back on ``--resume``), so a resumed
search sees bit-identical values. Metric names are the ``output.json`` keys in lower case
(``hover_time``, ``max_distance``, ``mass`` …) plus the counts, the hub and battery types, the
design's extent (``span``, ``length``, ``height``, ``size``) and its trimmed speed range.
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

import numpy as np

from ..physics.outputs import HOVER_TIME, INTERFERENCES, MASS, MAX_DISTANCE, MAX_SPEED, OUTPUT_KEYS, OUTPUT_UNITS
from ..pipeline.record import is_failed

Sense = Literal["max", "min"]
MetricKind = Literal["number", "integer", "category"]

#: record keys the search adds to each design's summary (so they reach records/ and index.parquet)
EXTENT_KEYS = ("length_m", "span_m", "height_m")
SPEED_RANGE_KEY = "trimmed_speed_range_m_s"
HASH_KEY = "design_hash"


@dataclass(frozen=True)
class DesignMetrics:
    """The measured facts of one evaluated design.

    Attributes
    ----------
    status
        ``ok``, ``no_trim`` or ``failed:<stage>``.
    output
        The 16 ``output.json`` values in :data:`~aircraftverse.physics.outputs.OUTPUT_KEYS` order
        (NaN when the physics stage did not run).
    n_propellers, n_wings
        Counts after symmetry expansion [-].
    hub_type, battery
        The hub node type and the battery choice.
    length_m, span_m, height_m
        Extent of the design's point cloud along x (fore–aft), y (lateral) and z [m]
        (NaN when the geometry stage did not run).
    trimmed_speeds
        Number of straight-flight speeds 0…50 m/s with a trim [-].
    speed_range_m_s
        Highest minus lowest trimmed speed [m/s] (0 with one or no trimmed speed).
    """

    status: str
    output: tuple[float, ...]
    n_propellers: int
    n_wings: int
    hub_type: str
    battery: str
    length_m: float = math.nan
    span_m: float = math.nan
    height_m: float = math.nan
    trimmed_speeds: int = 0
    speed_range_m_s: float = 0.0

    @property
    def is_ok(self) -> bool:
        """Whether every stage ran (``ok`` or ``no_trim``)."""
        return not is_failed(self.status)

    def output_value(self, key: str) -> float:
        """One ``output.json`` value by its key (e.g. ``"Hover_Time"``)."""
        return self.output[OUTPUT_KEYS.index(key)]

    @classmethod
    def from_meta(cls, meta: Mapping) -> "DesignMetrics":
        """The metrics of a stored design record (``records/design_<k>.json`` data)."""
        out = meta.get("output") or {}
        return cls(
            status=str(meta.get("status")),
            output=tuple(float(out[k]) if out.get(k) is not None else math.nan for k in OUTPUT_KEYS),
            n_propellers=int(meta.get("n_propellers") or 0),
            n_wings=int(meta.get("n_wings") or 0),
            hub_type=str(meta.get("hub_type") or ""),
            battery=str(meta.get("battery") or ""),
            length_m=_float(meta.get("length_m")),
            span_m=_float(meta.get("span_m")),
            height_m=_float(meta.get("height_m")),
            trimmed_speeds=int(meta.get("trimmed_speed_count") or 0),
            speed_range_m_s=_float(meta.get(SPEED_RANGE_KEY), 0.0),
        )


def _float(value, default: float = math.nan) -> float:
    return default if value is None else float(value)


def measurements(files: Mapping[str, bytes]) -> dict[str, float]:
    """The extent (from ``pointCloud.npy``) and trimmed speed range (from ``trims.npy``) of a record's files.

    Returns the summary entries :data:`EXTENT_KEYS` [m] and :data:`SPEED_RANGE_KEY` [m/s] that
    are present (none when the files are absent).
    """
    out: dict[str, float] = {}
    points = files.get("pointCloud.npy")
    if points is not None:
        pts = np.load(io.BytesIO(points), allow_pickle=False).astype(np.float64)
        if len(pts):
            extent = (pts.max(axis=0) - pts.min(axis=0)) / 1000.0
            out.update(zip(EXTENT_KEYS, (float(v) for v in extent)))
    trims = files.get("trims.npy")
    if trims is not None:
        table = np.load(io.BytesIO(trims), allow_pickle=False)
        speeds = np.flatnonzero(np.any(table != 0.0, axis=1))
        out[SPEED_RANGE_KEY] = float(speeds.max() - speeds.min()) if len(speeds) else 0.0
    return out


# --------------------------------------------------------------------------- the registry


@dataclass(frozen=True)
class Metric:
    """A named quantity of an evaluated design that objectives and constraints can use.

    Attributes
    ----------
    name
        Canonical name (lower case), e.g. ``hover_time``.
    unit
        Unit symbol (``s``, ``m``, ``kg``, ``m/s``, ``-``).
    sense
        The direction an objective on it takes by default.
    kind
        ``number``, ``integer`` or ``category`` (hub / battery types: constraints only).
    description
        One line for ``aircraftverse optimize --metrics``.
    structural
        Known from the tree alone (counts, hub type): the search keeps every candidate inside
        such a constraint instead of only penalising it.
    """

    name: str
    unit: str
    sense: Sense
    kind: MetricKind
    description: str
    extract: Callable[[DesignMetrics], float | str] = field(repr=False, compare=False)
    structural: bool = False

    def value(self, m: DesignMetrics) -> float | str:
        """The metric of one design (NaN where it was not measured)."""
        return self.extract(m)


def _output_metric(key: str, unit: str, sense: Sense, description: str) -> Metric:
    i = OUTPUT_KEYS.index(key)
    return Metric(key.lower(), unit, sense, "integer" if key == INTERFERENCES else "number", description,
                  lambda m, i=i: m.output[i])


_OUTPUT_INFO = {  # sense and description; units from physics.outputs
    INTERFERENCES: ("min", "number of intersecting part pairs"),
    MASS: ("min", "total mass"),
    "Batt_amps_ratio_MFD": ("min", "battery current / rating at the max-distance speed"),
    "Batt_amps_ratio_MxSpd": ("min", "battery current / rating at max speed"),
    "Distance_MxSpd": ("max", "distance flown at max speed"),
    MAX_DISTANCE: ("max", "longest distance over the trimmed speeds"),
    HOVER_TIME: ("max", "hover endurance (0: cannot hover)"),
    MAX_SPEED: ("max", "highest trimmed speed"),
    "Max_uc_at_MFD": ("min", "largest throttle at the max-distance speed"),
    "Mot_amps_ratio_MFD": ("min", "motor current / rating at the max-distance speed"),
    "Mot_amps_ratio_MxSpd": ("min", "motor current / rating at max speed"),
    "Mot_power_ratio_MFD": ("min", "motor power / rating at the max-distance speed"),
    "Mot_power_ratio_MxSpd": ("min", "motor power / rating at max speed"),
    "Power_MFD": ("min", "electric power at the max-distance speed"),
    "Power_MxSpd": ("min", "electric power at max speed"),
    "Speed_MFD": ("max", "the max-distance speed"),
}

_METRICS = [_output_metric(k, OUTPUT_UNITS[k], *_OUTPUT_INFO[k]) for k in OUTPUT_KEYS] + [
    Metric("n_propellers", "-", "max", "integer", "propellers after symmetry expansion",
           lambda m: float(m.n_propellers), structural=True),
    Metric("n_wings", "-", "max", "integer", "wings after symmetry expansion", lambda m: float(m.n_wings),
           structural=True),
    Metric("hub", "", "max", "category", "hub type (e.g. 4_Sym); constraints: hub in 4_Sym,6_Sym",
           lambda m: m.hub_type.removeprefix("ConnectedHub"), structural=True),
    Metric("battery", "", "max", "category", "battery choice; constraints: battery in NAME,NAME",
           lambda m: m.battery),
    Metric("length", "m", "min", "number", "fore-aft extent of the point cloud", lambda m: m.length_m),
    Metric("span", "m", "min", "number", "lateral extent of the point cloud (tip to tip)", lambda m: m.span_m),
    Metric("height", "m", "min", "number", "vertical extent of the point cloud", lambda m: m.height_m),
    Metric("size", "m", "min", "number", "largest of length, span and height",
           lambda m: max(m.length_m, m.span_m, m.height_m)),
    Metric("speed_range", "m/s", "max", "number", "highest minus lowest trimmed straight-flight speed",
           lambda m: m.speed_range_m_s),
    Metric("trimmed_speeds", "-", "max", "integer", "number of trimmed straight-flight speeds 0-50 m/s",
           lambda m: float(m.trimmed_speeds)),
]

#: every metric by canonical name
METRICS: Mapping[str, Metric] = MappingProxyType({m.name: m for m in _METRICS})
#: other accepted spellings (compared in lower case)
ALIASES: Mapping[str, str] = MappingProxyType({
    "hover": "hover_time", "hovertime": "hover_time", "endurance": "hover_time",
    "distance": "max_distance", "range": "max_distance", "speed": "max_speed",
    "props": "n_propellers", "propellers": "n_propellers", "n_props": "n_propellers",
    "wings": "n_wings", "hub_type": "hub", "hubs": "hub", "mass_kg": "mass", "weight": "mass",
    "interference": "interferences",
})


def find_metric(name: str) -> Metric | None:
    """The metric called ``name`` (any case, or an alias), or None."""
    key = name.strip().lower()
    return METRICS.get(ALIASES.get(key, key))


def metric_table() -> str:
    """A readable table of every metric (for ``aircraftverse optimize --metrics``)."""
    lines = [f"{'metric':<24}{'unit':<6}{'default':<9}description"]
    for m in METRICS.values():
        lines.append(f"{m.name:<24}{m.unit:<6}{m.sense if m.kind != 'category' else '-':<9}{m.description}")
    lines.append("aliases: " + ", ".join(f"{a}={c}" for a, c in ALIASES.items()))
    return "\n".join(lines)
