"""NSGA-II selection under constraints: pymoo's rank-and-crowding survival and a binary tournament.

Survival (elitist, parents + children): feasible designs first, ranked by non-dominated fronts
and, within the front that does not fit whole, by crowding distance (pymoo's ``RankAndCrowding``,
driven by an explicit ``numpy.random.Generator`` for its tie-breaks); infeasible designs after
them, by increasing constraint violation. With one objective the fronts are the sorted values.

Parents are picked by binary tournaments with Deb's rules (the rules of pymoo's NSGA-II
tournament): the lower violation wins if either is infeasible; else the dominating one; else the
larger crowding distance; else a coin flip.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Ranking:
    """Survivors of one selection round and their NSGA-II rank and crowding distance.

    Attributes
    ----------
    indices
        Positions (in the input arrays) of the survivors, best first.
    rank
        Front number of each survivor (0 = non-dominated; ``inf`` for an infeasible one).
    crowding
        Crowding distance of each survivor (``inf`` at the ends of a front; 0 if infeasible).
    """

    indices: np.ndarray
    rank: np.ndarray
    crowding: np.ndarray


def _pymoo():
    """pymoo's population, problem and survival classes (0.6.2 or later: explicit ``random_state``)."""
    import inspect

    from ..errors import AircraftVerseError

    try:
        from pymoo.core.population import Population
        from pymoo.core.problem import Problem
        from pymoo.operators.survival.rank_and_crowding import RankAndCrowding
    except ImportError as err:
        raise AircraftVerseError(f"optimize needs pymoo (`pip install 'aircraftverse[optimize]'`): {err}") from None
    if "random_state" not in inspect.signature(RankAndCrowding.do).parameters:
        raise AircraftVerseError("optimize needs pymoo >= 0.6.2 (survival with an explicit random_state); "
                                 "`pip install -U pymoo`")
    return Population, Problem, RankAndCrowding


def survive(losses: np.ndarray, violation: np.ndarray, n_survive: int, rng: np.random.Generator) -> Ranking:
    """Select ``n_survive`` of the designs (rows of ``losses``, to minimise) by NSGA-II survival.

    Parameters
    ----------
    losses
        (n, m) float: objective values to minimise (``inf`` allowed).
    violation
        (n,) float: constraint violation, 0 for a feasible design.
    n_survive
        How many to keep (at most n).
    rng
        Tie-breaks of the crowding sort.
    """
    Population, Problem, RankAndCrowding = _pymoo()
    losses = np.asarray(losses, dtype=float)
    violation = np.asarray(violation, dtype=float)
    n, m = losses.shape
    F = np.where(np.isfinite(losses), losses, np.finfo(float).max / 4)
    pop = Population.new("F", F, "G", violation[:, None])
    problem = Problem(n_var=1, n_obj=m, n_ieq_constr=1)
    idx = np.asarray(RankAndCrowding().do(problem, pop, n_survive=min(n_survive, n), random_state=rng,
                                          return_indices=True), dtype=int)
    ranks = pop.get("rank")
    crowd = pop.get("crowding")
    rank = np.array([np.inf if violation[i] > 0 or ranks[i] is None else float(ranks[i]) for i in idx])
    crowding = np.array([0.0 if violation[i] > 0 or crowd[i] is None else float(crowd[i]) for i in idx])
    return Ranking(idx, rank, crowding)


def dominates(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether loss vector ``a`` Pareto-dominates ``b`` (no worse in all, better in one)."""
    return bool(np.all(a <= b) and np.any(a < b))


def tournament(losses: np.ndarray, violation: np.ndarray, crowding: np.ndarray, rng: np.random.Generator) -> int:
    """Index of the winner of one binary tournament among the rows (Deb's constrained rules)."""
    n = len(violation)
    a, b = (int(i) for i in rng.choice(n, size=2, replace=n < 2))
    va, vb = violation[a], violation[b]
    if va > 0 or vb > 0:
        if va != vb:
            return a if va < vb else b
    elif dominates(losses[a], losses[b]):
        return a
    elif dominates(losses[b], losses[a]):
        return b
    elif crowding[a] != crowding[b]:
        return a if crowding[a] > crowding[b] else b
    return a if rng.random() < 0.5 else b


def pareto_front(losses: np.ndarray) -> np.ndarray:
    """Positions of the non-dominated rows of ``losses`` (all finite), in input order."""
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    losses = np.asarray(losses, dtype=float)
    if not len(losses):
        return np.zeros(0, dtype=int)
    return np.sort(np.asarray(NonDominatedSorting().do(losses, only_non_dominated_front=True), dtype=int))
