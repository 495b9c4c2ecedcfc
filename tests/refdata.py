"""Where the reference data lives (``../shared``), and a helper to skip cleanly when it is absent."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
REFERENCE = SHARED / "reference" / "aircraftverse"
REFERENCE_DESIGNS = ("design_1", "design_2", "design_3", "design_10", "design_11", "design_12", "design_14")


def require_shared(path: Path = SHARED) -> Path:
    """Skip the calling test with a clear reason when ``../shared`` (or a part of it) is absent."""
    if not SHARED.exists():
        pytest.skip("../shared is absent: the reference data lives in ../shared next to the repository")
    if not path.exists():
        pytest.skip(f"{path} is absent from ../shared")
    return path
