"""The geometry/physics stage glue: deterministic STEP bytes and evaluate() on generated designs."""

from __future__ import annotations

import hashlib

import pytest

from aircraftverse.catalog import Catalog
from aircraftverse.design import Generator, compile_netlist
from aircraftverse.geometry import place
from aircraftverse.geometry.brep import clear_solid_cache
from aircraftverse.geometry.step import clear_block_cache
from aircraftverse.pipeline import EvaluateOptions, evaluate
from aircraftverse.pipeline.stages import STEP_TIMESTAMP, step_bytes
from aircraftverse.pipeline.record import StatusKind

CAT = Catalog.load()
GEN = Generator(catalog=CAT)


def _asm(k):
    return place(compile_netlist(GEN.design(11, k), CAT), CAT)


@pytest.mark.slow  # left out of make test-fast (under 2 minutes); make test runs it
def test_step_bytes_do_not_depend_on_what_was_built_before():
    clear_solid_cache()
    clear_block_cache()
    fresh = hashlib.sha256(step_bytes(_asm(10))).hexdigest()
    for k in (1, 2, 3, 13, 14, 19):  # fill the solid cache and the writer's counters
        step_bytes(_asm(k))
    data = step_bytes(_asm(10))  # every shape from the caches now
    assert hashlib.sha256(data).hexdigest() == fresh
    assert STEP_TIMESTAMP in data and b"NEXT_ASSEMBLY_USAGE_OCCURRENCE('1'" in data


def test_evaluate_gives_the_eight_files_and_a_status():
    rec = evaluate(GEN.design(11, 2), CAT, EvaluateOptions(points=500, turns=False), k=2, seed=11)
    assert rec.is_ok and rec.status.kind in (StatusKind.OK, StatusKind.NO_TRIM)
    assert len(rec.files) == 8
    assert rec.summary.output["Mass"] > 0 and set(rec.timings_s) >= {"design", "geometry", "physics"}
