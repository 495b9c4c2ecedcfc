"""The evaluated design: every artefact in memory, per-stage timings and a status."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from enum import Enum
from typing import TYPE_CHECKING

from ..design.load import LOW_LEVEL, SEQ, TREE

if TYPE_CHECKING:
    import numpy as np

#: the eight files of an AircraftVerse design folder, in the order they are produced
DESIGN_FILES = (
    TREE,
    SEQ,
    LOW_LEVEL,
    "Geom.stp",
    "cadfile.stl",
    "pointCloud.npy",
    "output.json",
    "trims.npy",
)

STATUS_OK = "ok"
STATUS_NO_TRIM = "no_trim"
STATUS_MISSING_OUTPUT = "missing_output"
FAILED = "failed"


class StatusKind(str, Enum):
    """What became of a design: every stage ran (and something trimmed, or nothing did), or a stage failed."""

    OK = STATUS_OK
    NO_TRIM = STATUS_NO_TRIM
    MISSING_OUTPUT = STATUS_MISSING_OUTPUT  # an original-layout folder without output.json
    FAILED = FAILED


@dataclass(frozen=True)
class Status:
    """A design's status: its kind, and for a failure the stage that failed.

    Written to records and the index as text: ``ok``, ``no_trim`` or ``failed:<stage>``.
    """

    kind: StatusKind = StatusKind.OK
    stage: str | None = None

    @classmethod
    def failed(cls, stage: str) -> "Status":
        """The status of a design whose ``stage`` raised."""
        return cls(StatusKind.FAILED, stage)

    @classmethod
    def parse(cls, text) -> "Status":
        """The status written as ``text`` (a record's or an index row's ``status``)."""
        text = str(text)
        if text.startswith(FAILED):
            return cls(StatusKind.FAILED, text.partition(":")[2] or None)
        try:
            return cls(StatusKind(text))
        except ValueError:
            raise ValueError(f"unknown design status {text!r}") from None

    @property
    def is_ok(self) -> bool:
        """Whether no stage failed (``ok``, ``no_trim`` or, for an original-layout folder, ``missing_output``)."""
        return self.kind is not StatusKind.FAILED

    def __str__(self) -> str:
        return f"{FAILED}:{self.stage}" if self.kind is StatusKind.FAILED else self.kind.value


def is_failed(status) -> bool:
    """Whether a status (a :class:`Status` or its text, as records and index rows hold it) is a failure."""
    return not status.is_ok if isinstance(status, Status) else str(status).startswith(FAILED)


def failed_mask(column) -> "np.ndarray":
    """Boolean array: which entries of an index's ``status`` column are failures."""
    import numpy as np

    return np.fromiter((is_failed(s) for s in column), dtype=bool, count=len(column))


def status_kinds(column) -> list[str]:
    """The kind (``ok``, ``no_trim``, ``failed`` …) of each entry of a ``status`` column (the stage left out)."""
    return [FAILED if is_failed(s) else str(s) for s in column]


@dataclass
class DesignSummary:
    """Flat facts of one evaluated design for its record and the dataset index; a field a stage that did not run
    would fill stays None.

    Attributes
    ----------
    hub_type, battery
        The hub node type and the battery choice.
    n_propellers, n_wings, n_batteries, n_components, sequence_length
        Counts: propellers and wings after symmetry, batteries, netlist components, sequence entries [-].
    mass_kg
        Mass from the geometry stage [kg].
    interference_count
        Interfering part pairs [-].
    drag_X_fuseuu_m2, drag_Y_fusevv_m2, drag_Z_fuseww_m2
        Drag areas along the body axes [m²].
    geometry_times_s
        Seconds per geometry step (``time_geometry_<step>_s`` in the row).
    output
        The ``output.json`` data.
    trimmed_speed_count
        Straight-flight speeds with a trim [-].
    traceback
        The failed stage's traceback (kept in the record, never in the index).
    extra
        Facts a caller adds (e.g. the search's extents and design hash), written into the row as they are.
    """

    hub_type: str | None = None
    n_propellers: int | None = None
    n_wings: int | None = None
    n_batteries: int | None = None
    battery: str | None = None
    n_components: int | None = None
    sequence_length: int | None = None
    mass_kg: float | None = None
    interference_count: int | None = None
    drag_X_fuseuu_m2: float | None = None
    drag_Y_fusevv_m2: float | None = None
    drag_Z_fuseww_m2: float | None = None
    geometry_times_s: dict[str, float] = field(default_factory=dict)
    output: dict | None = None
    trimmed_speed_count: int | None = None
    traceback: str | None = None
    extra: dict = field(default_factory=dict)

    def to_row(self) -> dict:
        """The facts as a flat mapping (the keys a design record holds), leaving out unset ones and the traceback."""
        row = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in _NOT_FLAT}
        row = {k: v for k, v in row.items() if v is not None}
        row.update({f"time_geometry_{step}_s": float(s) for step, s in self.geometry_times_s.items()})
        row.update(self.extra)
        return row

    @classmethod
    def from_row(cls, row: dict) -> "DesignSummary":
        """The summary of a design record read back (keys that are not summary facts go to ``extra``)."""
        known = {f.name for f in fields(cls)} - _NOT_FLAT
        out = cls(**{k: row[k] for k in known if k in row}, traceback=row.get("traceback"))
        for key, value in row.items():
            if key.startswith("time_geometry_") and key.endswith("_s"):
                out.geometry_times_s[key[len("time_geometry_"):-2]] = value
            elif key not in known and key not in RECORD_KEYS:
                out.extra[key] = value
        return out

    def index_facts(self) -> dict:
        """The numeric facts of the index row: every number of :meth:`to_row` but the ``output.json`` data."""
        return {k: v for k, v in self.to_row().items()
                if isinstance(v, (int, float)) and not isinstance(v, bool) and k != "output"}


_NOT_FLAT = frozenset({"geometry_times_s", "traceback", "extra"})
#: the keys of a design record besides its summary (pipeline.store.record_meta)
RECORD_KEYS = frozenset({"k", "name", "seed", "status", "error", "timings_s", "traceback"})


@dataclass
class DesignRecord:
    """One design after evaluation.

    Attributes
    ----------
    name
        The tree's name (``design_<k>_<hex>``).
    k
        Index of the design in its dataset (``design_<k>`` folder), or None.
    files
        File name → bytes for every artefact produced so far (a subset of :data:`DESIGN_FILES`).
    status
        :class:`Status`: ``ok``, ``no_trim`` (evaluated, but no speed trimmed) or failed at a stage.
    error
        The error message of a failed stage, else None.
    timings_s
        Seconds per stage (``design``, ``geometry``, ``physics``, …).
    summary
        :class:`DesignSummary`: flat facts for the dataset index (hub type, counts, ``output.json``, mass …).
    """

    name: str
    k: int | None = None
    files: dict[str, bytes] = field(default_factory=dict)
    status: Status = field(default_factory=Status)
    error: str | None = None
    timings_s: dict[str, float] = field(default_factory=dict)
    summary: DesignSummary = field(default_factory=DesignSummary)

    @property
    def is_ok(self) -> bool:
        """Whether every stage ran (``ok`` or ``no_trim``)."""
        return self.status.is_ok

    @property
    def failed_stage(self) -> str | None:
        """The stage that failed, or None."""
        return self.status.stage
