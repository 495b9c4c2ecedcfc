"""The evaluated design: every artefact in memory, per-stage timings and a status."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..design.load import LOW_LEVEL, SEQ, TREE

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
        ``ok``, ``no_trim`` (evaluated, but no speed trimmed) or ``failed:<stage>``.
    error
        The error message of a failed stage, else None.
    timings_s
        Seconds per stage (``design``, ``geometry``, ``physics``, …).
    summary
        Flat facts for the dataset index (hub type, counts, every ``output.json`` key, mass …).
    """

    name: str
    k: int | None = None
    files: dict[str, bytes] = field(default_factory=dict)
    status: str = STATUS_OK
    error: str | None = None
    timings_s: dict[str, float] = field(default_factory=dict)
    summary: dict = field(default_factory=dict)

    @property
    def is_ok(self) -> bool:
        """Whether every stage ran (``ok`` or ``no_trim``)."""
        return not self.status.startswith("failed")

    @property
    def failed_stage(self) -> str | None:
        """The stage that failed, or None."""
        return self.status.split(":", 1)[1] if self.status.startswith("failed:") else None
