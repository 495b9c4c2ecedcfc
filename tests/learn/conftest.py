"""Shared fixtures of the learn tests: catalog, tokenizer and a few generated designs (no ../shared needed)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def catalog():
    """The project catalog (committed data)."""
    from aircraftverse.catalog import Catalog

    return Catalog.load()


@pytest.fixture(scope="session")
def tokenizer(catalog):
    """The default 749-dim tokenizer (raises on unknown keys and values)."""
    from aircraftverse.learn import Tokenizer

    return Tokenizer(catalog=catalog)


@pytest.fixture(scope="session")
def generated():
    """Forty generated designs (seed 0, k = 1…40), each with its tree and compiled netlist."""
    from aircraftverse.design import DEFAULT_CONFIG, Generator

    gen = Generator(DEFAULT_CONFIG)
    return [gen.draw(0, k, compile=True) for k in range(1, 41)]


@pytest.fixture(scope="session")
def sequences(generated):
    """The ``design_seq.json`` entries of the generated designs."""
    from aircraftverse.design import to_sequence

    return [to_sequence(d.tree) for d in generated]
