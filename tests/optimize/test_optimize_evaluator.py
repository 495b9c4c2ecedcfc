"""The evaluator: one evaluation per design (hash cache), stored records read back, the search files only."""

from __future__ import annotations

import json

import pytest

from aircraftverse.design.generator import Generator
from aircraftverse.optimize.evaluator import SEARCH_FILES, Candidate, Evaluator, stored_records
from aircraftverse.optimize.metrics import EXTENT_KEYS, HASH_KEY, SPEED_RANGE_KEY
from aircraftverse.optimize.treeops import design_hash


def _candidate(k: int, seed: int = 2) -> Candidate:
    tree = Generator().design(seed, k)
    return Candidate(k, tree, design_hash(tree), f"generator:{k}")


def test_a_design_is_evaluated_once_and_stored(tmp_path):
    c1, c2 = _candidate(1), _candidate(2)
    with Evaluator(tmp_path, seed=2) as ev:
        first = ev.run([c1, c2])
        assert ev.evaluated == 2 and [e.k for e in first] == [1, 2]
        again = ev.run([c1])  # the same design: free
        assert ev.evaluated == 2 and again[0].reused and again[0].metrics == first[0].metrics
    for k in (1, 2):
        folder = tmp_path / f"design_{k}"
        assert sorted(p.name for p in folder.iterdir()) == sorted(SEARCH_FILES)
        meta = json.loads((tmp_path / "records" / f"design_{k}.json").read_text())
        assert meta[HASH_KEY] == (c1 if k == 1 else c2).design_hash
        assert all(key in meta for key in (*EXTENT_KEYS, SPEED_RANGE_KEY)) or meta["status"].startswith("failed")


def test_a_resumed_evaluator_reads_back_what_matches(tmp_path):
    c1, c2 = _candidate(1), _candidate(2)
    with Evaluator(tmp_path, seed=2) as ev:
        first = ev.run([c1])
    assert set(stored_records(tmp_path)) == {1}
    with Evaluator(tmp_path, seed=2, resume=True) as ev:
        out = ev.run([c1, c2])
        assert ev.evaluated == 1 and out[0].reused and not out[1].reused
        assert out[0].metrics == first[0].metrics
    # a record whose design differs from the candidate's is evaluated again
    other = Candidate(1, c2.tree, c2.design_hash, "x")
    with Evaluator(tmp_path, seed=2, resume=True) as ev:
        ev.run([other])
        assert ev.evaluated == 1


def test_an_incomplete_folder_is_not_read_back(tmp_path):
    c1 = _candidate(1)
    with Evaluator(tmp_path, seed=2) as ev:
        ev.run([c1])
    (tmp_path / "design_1" / "trims.npy").unlink()
    assert stored_records(tmp_path) == {}


def test_surrogate_screen_ranks_proposals():
    pytest.importorskip("lightgbm")
    from aircraftverse.catalog import Catalog
    from aircraftverse.optimize.objectives import SearchProblem
    from aircraftverse.optimize.surrogate import SurrogateScreen

    problem = SearchProblem.parse(["hover_time"], ["interferences==0"])
    screen = SurrogateScreen.load(problem, Catalog.load())
    trees = [Generator().design(5, k) for k in range(1, 13)]
    chosen = screen.select(trees, 4, problem)
    assert len(chosen) == 4 and len(set(chosen)) == 4 and all(0 <= i < 12 for i in chosen)
    assert chosen == screen.select(trees, 4, problem)
    predicted = screen.predict(trees)
    assert all(m.output_value("Hover_Time") >= 0 for m in predicted)
    # an interference constraint sees 0 or 1, so that a predicted-clean child counts as feasible
    assert {m.output_value("Interferences") for m in predicted} <= {0.0, 1.0}


def test_surrogate_refuses_uncovered_objectives():
    from aircraftverse.catalog import Catalog
    from aircraftverse.errors import AircraftVerseError
    from aircraftverse.optimize.objectives import SearchProblem
    from aircraftverse.optimize.surrogate import SurrogateScreen

    with pytest.raises(AircraftVerseError, match="no predictor for span"):
        SurrogateScreen.load(SearchProblem.parse(["span:min"]), Catalog.load())
