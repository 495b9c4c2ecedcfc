"""Where the physics reference data lives (../shared), and a helper to skip when it is absent."""

from __future__ import annotations

from pathlib import Path


SHARED = Path(__file__).resolve().parents[2] / ".." / "shared"
SWRI = SHARED / "reference" / "swri_fdm_example"
DESIGNS = SHARED / "reference" / "aircraftverse"


def need(path: Path) -> Path:
    """Skip the test when a ../shared reference file is missing."""
    from refdata import require_shared

    return require_shared(path)
