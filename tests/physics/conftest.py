"""Shared fixtures of the physics tests: the ../shared reference data (skipped when absent)."""

from __future__ import annotations

from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared"
SWRI = SHARED / "reference" / "swri_fdm_example"
DESIGNS = SHARED / "reference" / "aircraftverse"


def need(path: Path) -> Path:
    """Skip the test when a ../shared reference file is missing."""
    if not path.exists():
        pytest.skip(f"reference data {path} not available (needs ../shared next to the repository)")
    return path


@pytest.fixture(scope="session")
def swri_model():
    from aircraftverse.physics import AircraftModel

    return AircraftModel.from_namelist(need(SWRI / "fdm_input_8prop.inp"))


@pytest.fixture(scope="session")
def swri_output():
    from aircraftverse.physics import read_fdm_output

    return read_fdm_output(need(SWRI / "fdm_output_8prop.out"))


@pytest.fixture(scope="session")
def swri_report(swri_model):
    from aircraftverse.physics import sweep

    return sweep(swri_model, turns=True)
