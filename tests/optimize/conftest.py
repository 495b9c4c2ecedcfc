"""Shared runs of the optimize tests: small budgets (16–30 evaluations), one worker, session-scoped."""

from __future__ import annotations

import pytest

pytest.importorskip("pymoo")
pytest.importorskip("manifold3d")  # the geometry stage
pytest.importorskip("pandas")

#: the constraints of the shared single-objective run (structural ones included)
EVOLVE_CONSTRAINTS = ("interferences==0", "2<=props<=8", "mass<=15", "wings<=4")


@pytest.fixture(scope="session")
def evolve_spec():
    """A single-objective search small enough for a test (24 evaluations, population 4)."""
    from aircraftverse.optimize import OptimizeSpec

    return OptimizeSpec(("hover_time",), EVOLVE_CONSTRAINTS, budget=24, seed=7)


@pytest.fixture(scope="session")
def evolve_run(evolve_spec, tmp_path_factory):
    """The result of :func:`evolve_spec`'s run with one worker."""
    from aircraftverse.optimize import optimize

    return optimize(evolve_spec, tmp_path_factory.mktemp("evolve") / "run", workers=1)


@pytest.fixture(scope="session")
def pareto_run(tmp_path_factory):
    """A two-objective search (hover time vs mass), 16 evaluations."""
    from aircraftverse.optimize import OptimizeSpec, optimize

    spec = OptimizeSpec(("hover_time", "mass:min"), ("interferences<=2",), budget=16, seed=3)
    return optimize(spec, tmp_path_factory.mktemp("pareto") / "run", workers=1)
