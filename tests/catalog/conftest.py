"""Shared fixtures for the catalog tests: the location of ``../shared/data`` (skip when absent)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
#: ``../shared/data`` next to the repository (override with AIRCRAFTVERSE_SHARED_DATA).
SHARED_DATA = Path(os.environ.get("AIRCRAFTVERSE_SHARED_DATA", REPO_ROOT.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Path of ``../shared/data``; skips the test when that folder is not present."""
    if not (SHARED_DATA / "apc_per3").is_dir() or not (SHARED_DATA / "corpus").is_dir():
        from refdata import require_shared

        require_shared(SHARED_DATA / "corpus")
        pytest.skip(f"source data folder {SHARED_DATA} incomplete (only needed to rebuild/verify)")
    return SHARED_DATA
