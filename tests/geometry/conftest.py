"""Shared fixtures of the geometry tests: reference designs and component specs from ../shared."""

from __future__ import annotations

import pytest

from georef import DESIGNS, REFERENCE
from refdata import require_shared


@pytest.fixture(scope="session")
def specs():
    """Component specs from the project catalog (committed data; no ../shared needed)."""
    from aircraftverse.geometry.specs import default_specs

    return default_specs()


@pytest.fixture(scope="session")
def ref_netlists():
    require_shared(REFERENCE)
    from aircraftverse.design.netlist import load_netlist

    return {d: load_netlist(REFERENCE / d / "design_low_level.json") for d in DESIGNS}


@pytest.fixture(scope="session")
def ref_assemblies(ref_netlists, specs):
    from aircraftverse.geometry import place

    return {d: place(nl, specs) for d, nl in ref_netlists.items()}
