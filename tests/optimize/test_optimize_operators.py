"""The variation operators keep every child valid; selection follows NSGA-II's constrained rules."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aircraftverse.catalog import Catalog
from aircraftverse.design import count_parts, validate
from aircraftverse.design import nodes as n
from aircraftverse.design.tree_io import dumps_tree
from aircraftverse.optimize.objectives import SearchProblem
from aircraftverse.optimize.operators import Variation
from aircraftverse.optimize.run import generator_for
from aircraftverse.optimize.selection import pareto_front, survive, tournament
from aircraftverse.optimize.treeops import design_hash, named, segment_sites


@pytest.fixture(scope="module")
def catalog():
    return Catalog.load()


def _children(problem, catalog, n_children=120, seed=0):
    gen = generator_for(problem, catalog)
    var = Variation(gen, catalog, problem.limits())
    parents = [gen.design(seed, k) for k in range(1, 21)]
    rng = np.random.default_rng(seed)
    out, ops = [], set()
    while len(out) < n_children:
        a, b = (parents[i] for i in rng.integers(len(parents), size=2))
        child = var.child(a, b, rng)
        if child is not None:
            out.append(child.tree)
            ops.update(child.origin.split("+"))
            parents[int(rng.integers(len(parents)))] = child.tree  # let children breed too
    return gen, out, ops


def test_children_are_valid_and_every_operator_is_used(catalog):
    problem = SearchProblem.parse(["hover_time"])
    gen, children, ops = _children(problem, catalog)
    assert {"param", "pair", "battery", "subtree", "xsub"} <= ops, ops
    for tree in children:
        assert validate(tree, catalog) == []
        assert tree.hub.node_type in n.GENERATED_HUB_TYPES
        # the fuselage follows the battery (the generator's sizing)
        assert tree == gen.size(tree)
    assert len({design_hash(t) for t in children}) > len(children) // 2


def test_children_keep_the_structural_constraints(catalog):
    problem = SearchProblem.parse(["hover_time"], ["4<=props<=6", "wings==0", "hub in 4_Sym,6_Sym,4_2_2"])
    _, children, _ = _children(problem, catalog, n_children=60, seed=1)
    for tree in children:
        c = count_parts(tree)
        assert 4 <= c.propellers <= 6 and c.wings == 0
        assert tree.hub.node_type in ("ConnectedHub4_Sym", "ConnectedHub6_Sym", "ConnectedHub4_2_2")


def test_segments_stay_with_their_generator_source(catalog):
    """No wing ever lands on a centre-line arm (the centre generator never draws one)."""
    problem = SearchProblem.parse(["max_distance"])
    gen, children, _ = _children(problem, catalog, n_children=80, seed=2)
    for tree in children:
        for site in segment_sites(tree, gen.config):
            node = tree
            for f in site.path:
                node = getattr(node, f)
            if site.source == "center":
                assert node.node_type not in ("WingArm", "AngledWingArm"), site.path


def test_named_copies_have_no_shared_nodes(catalog):
    gen = generator_for(SearchProblem.parse(["hover_time"]), catalog)
    tree = next(t for t in (gen.design(0, k) for k in range(1, 100)) if len(t.hub.child_fields()) >= 2)
    fields = tree.hub.child_fields()
    arm = getattr(tree.hub, fields[0])
    shared = dataclasses.replace(tree, hub=dataclasses.replace(tree.hub, **{f: arm for f in fields}))
    copy = named(shared, 5, design_hash(shared))
    assert copy.name == f"design_5_{design_hash(shared)[:32]}"
    assert getattr(copy.hub, fields[0]) == getattr(copy.hub, fields[1])
    assert getattr(copy.hub, fields[0]) is not getattr(copy.hub, fields[1])
    assert dumps_tree(copy) == dumps_tree(dataclasses.replace(shared, name=copy.name))


def test_design_hash_ignores_the_name(catalog):
    tree = generator_for(SearchProblem.parse(["hover_time"]), catalog).design(0, 1)
    assert design_hash(tree) == design_hash(dataclasses.replace(tree, name="other"))
    assert design_hash(tree) != design_hash(generator_for(SearchProblem.parse(["hover_time"]), catalog).design(0, 2))


def test_survival_puts_feasible_fronts_first():
    losses = np.array([[1.0, 2.0], [2.0, 1.0], [1.5, 1.5], [3.0, 3.0], [0.0, 0.0], [0.5, 0.5]])
    violation = np.array([0, 0, 0, 0, 2.0, 1.0])
    r = survive(losses, violation, 5, np.random.default_rng(0))
    assert set(r.indices[:3]) == {0, 1, 2} and r.indices[3] == 3 and r.indices[4] == 5
    assert list(r.rank[:4]) == [0, 0, 0, 1] and np.isinf(r.rank[4])
    again = survive(losses, violation, 5, np.random.default_rng(0))
    assert list(again.indices) == list(r.indices)


def test_tournament_rules():
    losses = np.array([[5.0], [1.0]])
    rng = np.random.default_rng(0)
    # the lower violation wins, whatever the objective
    assert {tournament(losses, np.array([0.0, 3.0]), np.zeros(2), rng) for _ in range(50)} == {0}
    # both feasible: the dominating one wins
    assert {tournament(losses, np.zeros(2), np.zeros(2), rng) for _ in range(50)} == {1}
    # equal losses: the larger crowding distance wins
    same = np.array([[1.0], [1.0]])
    assert {tournament(same, np.zeros(2), np.array([0.5, np.inf]), rng) for _ in range(50)} == {1}


def test_pareto_front():
    pts = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [2.5, 2.5], [1.0, 3.0]])
    assert list(pareto_front(pts)) == [0, 1, 2, 4]
