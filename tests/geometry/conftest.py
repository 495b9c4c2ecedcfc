"""Shared fixtures of the geometry tests: the catalog and the reference designs from ../shared."""

from __future__ import annotations

import pytest

from georef import DESIGNS, REFERENCE
from refdata import require_shared


@pytest.fixture(scope="session")
def catalog():
    """The project catalog (committed data; no ../shared needed)."""
    from aircraftverse.catalog import Catalog

    return Catalog.load()


@pytest.fixture(scope="session")
def ref_netlists():
    require_shared(REFERENCE)
    from aircraftverse.design.netlist import load_netlist

    return {d: load_netlist(REFERENCE / d / "design_low_level.json") for d in DESIGNS}


@pytest.fixture(scope="session")
def ref_assemblies(ref_netlists, catalog):
    from aircraftverse.geometry import place

    return {d: place(nl, catalog) for d, nl in ref_netlists.items()}
