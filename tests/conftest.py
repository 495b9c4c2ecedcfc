"""Shared test fixtures: the reference designs of ``../shared`` (tests skip when it is absent)."""

from __future__ import annotations

import pytest
from refdata import REFERENCE, REFERENCE_DESIGNS, require_shared


@pytest.fixture(params=REFERENCE_DESIGNS)
def reference_design(request):
    """Folder of one reference AircraftVerse design (parametrised over all seven)."""
    return require_shared(REFERENCE / request.param)
