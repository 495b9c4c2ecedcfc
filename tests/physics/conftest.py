"""Shared fixtures of the physics tests: the ../shared reference data (skipped when absent)."""

from __future__ import annotations

import pytest

from physref import DESIGNS, SHARED, SWRI, need  # noqa: F401


@pytest.fixture(scope="session")
def catalog():
    """The project catalog (committed data)."""
    from aircraftverse.catalog import Catalog

    return Catalog.load()


@pytest.fixture(scope="session")
def swri_model():
    from aircraftverse.physics import model_from_namelist_file

    return model_from_namelist_file(need(SWRI / "fdm_input_8prop.inp"))


@pytest.fixture(scope="session")
def swri_output():
    from aircraftverse.physics import read_fdm_output

    return read_fdm_output(need(SWRI / "fdm_output_8prop.out"))


@pytest.fixture(scope="session")
def swri_report(swri_model):
    from aircraftverse.physics import sweep

    return sweep(swri_model, turns=True)
