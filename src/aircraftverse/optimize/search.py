"""The search loops: ``evolve`` (NSGA-II over design trees) and ``random`` (the generator as a baseline).

Both number the designs they evaluate k = 1, 2, … in proposal order and spend exactly
``budget`` real evaluations; a design whose hash was already seen is never proposed again.

* ``random``: generator draws 1, 2, … of the run's seed (design k is ``build --seed S``'s design k
  while no draw repeats), evaluated in batches.
* ``evolve``: an initial population of generator draws, then generations of children made by
  :class:`~aircraftverse.optimize.operators.Variation` from tournament-selected parents, and
  NSGA-II survival of parents + children (:mod:`~aircraftverse.optimize.selection`). Every random
  choice of generation g comes from ``SeedSequence([seed, 0x6f7074, g])``. With ``surrogate``,
  each generation proposes several times more children than it evaluates and keeps those the
  learned predictors rank best (:mod:`~aircraftverse.optimize.surrogate`); the budget still
  counts real evaluations only.

Determinism and resumption: the proposals depend only on the seed and on the evaluation results,
and each result is stored as soon as it exists, so a resumed run replays the search from the start,
reads back every design the interrupted run finished (no evaluation spent) and continues with
the rest: the history is the uninterrupted run's.
"""

from __future__ import annotations

import math

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._progress import ProgressBar
from ..design.generator import Generator
from ..design.nodes import DesignTree
from .evaluator import Candidate, Evaluation, Evaluator
from .history import History, HistoryRow
from .objectives import SearchProblem
from .operators import Variation
from .selection import survive, tournament
from .treeops import design_hash, named

#: designs per evaluation batch of the random method (only the progress granularity depends on it)
RANDOM_BATCH = 50
#: child attempts per slot before a fresh generator draw fills it
MAX_CHILD_TRIES = 100
_GENERATION_TAG = 0x6F7074


def generation_rng(seed: int, generation: int) -> np.random.Generator:
    """The random generator of one generation of a run."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), _GENERATION_TAG, int(generation)]))


@dataclass
class Member:
    """A member of the population: the evaluated design with its scores."""

    k: int
    tree: DesignTree
    losses: np.ndarray
    violation: float


class SearchRun:
    """One run of a search: proposes candidates, has them evaluated, keeps the history.

    Parameters
    ----------
    problem
        Objectives and constraints.
    generator
        The generator (limits and hub types of the structural constraints applied).
    variation
        The operators (evolve only).
    evaluator
        Where candidates are evaluated.
    seed, budget
        The run's seed and number of real evaluations.
    on_batch
        Called with the history after every evaluated batch (checkpoints, progress).
    on_result
        Called with every history row as soon as it exists.
    screen
        Optional surrogate pre-screen (see :mod:`~aircraftverse.optimize.surrogate`).
    """

    def __init__(self, problem: SearchProblem, generator: Generator, variation: Variation | None,
                 evaluator: Evaluator, seed: int, budget: int, *,
                 on_batch: Callable[[History], None] | None = None,
                 on_result: Callable[[HistoryRow], None] | None = None, screen=None):
        self.problem = problem
        self.gen = generator
        self.variation = variation
        self.evaluator = evaluator
        self.seed = int(seed)
        self.budget = int(budget)
        self.history = History(problem)
        self.on_batch = on_batch
        self.on_result = on_result
        self.screen = screen
        self.members: dict[int, Member] = {}
        self._seen: set[str] = set()
        self._k = 0
        self._draws = 0

    # ------------------------------------------------------------------ proposals

    def _accept(self, tree: DesignTree, digest: str, origin: str, parents=(), generation: int = 0,
                keep_name: bool = False) -> Candidate:
        self._k += 1
        self._seen.add(digest)
        tree = tree if keep_name else named(tree, self._k, digest)
        return Candidate(self._k, tree, digest, origin, tuple(parents), generation)

    def _draw(self, exclude: set[str] = frozenset()) -> tuple[DesignTree, str, str]:
        while True:
            self._draws += 1
            tree = self.gen.design(self.seed, self._draws)
            digest = design_hash(tree)
            if digest not in self._seen and digest not in exclude:
                return tree, digest, f"generator:{self._draws}"

    def from_generator(self, generation: int) -> Candidate:
        """The next generator draw that is not a repeat, as the next candidate."""
        tree, digest, origin = self._draw()
        return self._accept(tree, digest, origin, generation=generation, keep_name=True)

    # ------------------------------------------------------------------ evaluation

    def evaluate(self, batch: list[Candidate]) -> list[Member]:
        """Evaluate a batch, add its rows to the history, return the members."""
        results: list[Evaluation] = self.evaluator.run(batch)
        members = []
        for cand, res in zip(batch, results):
            row = self.history.add(cand, res)
            if self.on_result:
                self.on_result(row)
            member = Member(cand.k, cand.tree, np.array(row.losses), row.violation)
            self.members[cand.k] = member
            members.append(member)
        if self.on_batch:
            self.on_batch(self.history)
        return members

    # ------------------------------------------------------------------ the methods

    def run_random(self) -> History:
        """Evaluate ``budget`` generator draws."""
        batch_no = 0
        while self._k < self.budget:
            n = min(RANDOM_BATCH, self.budget - self._k)
            self.evaluate([self.from_generator(batch_no) for _ in range(n)])
            batch_no += 1
        return self.history

    def run_evolve(self, population: int) -> History:
        """NSGA-II: an initial population of generator draws, then generations until the budget is spent."""
        pop = self.evaluate([self.from_generator(0) for _ in range(min(population, self.budget))])
        rng = generation_rng(self.seed, 0)
        ranking = survive(_losses(pop), _violations(pop), len(pop), rng)
        pop = [pop[i] for i in ranking.indices]
        crowding = ranking.crowding
        generation = 0
        while self._k < self.budget:
            generation += 1
            rng = generation_rng(self.seed, generation)
            n_children = min(population, self.budget - self._k)
            children = self._children(pop, crowding, n_children, generation, rng)
            merged = pop + self.evaluate(children)
            ranking = survive(_losses(merged), _violations(merged), population, rng)
            pop = [merged[i] for i in ranking.indices]
            crowding = ranking.crowding
        return self.history

    def _children(self, pop: list[Member], crowding: np.ndarray, n: int, generation: int,
                  rng: np.random.Generator) -> list[Candidate]:
        losses, violation = _losses(pop), _violations(pop)
        factor = self.screen.factor if self.screen is not None else 1
        proposals: list[tuple[DesignTree, str, str, tuple[int, ...]]] = []
        pending: set[str] = set()
        for _ in range(n * factor):
            found = None
            for _try in range(MAX_CHILD_TRIES):
                a = pop[tournament(losses, violation, crowding, rng)]
                b = pop[tournament(losses, violation, crowding, rng)]
                child = self.variation.child(a.tree, b.tree, rng)
                if child is None:
                    continue
                digest = design_hash(child.tree)
                if digest in self._seen or digest in pending:
                    continue
                parents = (a.k, b.k) if child.origin.startswith("x") else (a.k,)
                found = (child.tree, digest, child.origin, parents)
                break
            if found is None:  # the operators are stuck: a fresh draw keeps the search going
                tree, digest, origin = self._draw(pending)
                found = (tree, digest, origin, ())
            pending.add(found[1])
            proposals.append(found)
        if self.screen is not None:
            order = self.screen.select([p[0] for p in proposals], n, self.problem)
            proposals = [proposals[i] for i in order]
        return [self._accept(tree, digest, origin, parents, generation, keep_name=origin.startswith("generator"))
                for tree, digest, origin, parents in proposals[:n]]


def _losses(pop: list[Member]) -> np.ndarray:
    return np.array([m.losses for m in pop], dtype=float)


def _violations(pop: list[Member]) -> np.ndarray:
    return np.array([m.violation for m in pop], dtype=float)


class Progress:
    """Search progress on stderr (:class:`~aircraftverse._progress.ProgressBar`) with the best value so far."""

    def __init__(self, total: int, problem: SearchProblem, quiet: bool):
        self.problem = problem
        self._best = ""
        self.bar = ProgressBar(total, "design", quiet=quiet, line=self._line)

    def _line(self, done: int, total: int, elapsed_s: float) -> str:
        return f"{done}/{total} evaluations, {elapsed_s:.0f} s, best so far: {self._best}"

    def best_text(self, history: History) -> str:
        """The best-so-far values (and the front size of a Pareto search) as short text ("none feasible yet"
        before the first feasible design)."""
        if all(math.isnan(b) for b in history.best):
            return "none feasible yet"
        parts = [f"{o.name} {b:.4g}" for o, b in zip(self.problem.objectives, history.best)]
        if self.problem.is_multi:
            parts.append(f"front {history.front_size}")
        return ", ".join(parts)

    def update(self, row: HistoryRow, history: History) -> None:
        """Count one more evaluated design."""
        self._best = self.best_text(history)
        self.bar.update(1, postfix="best " + self._best)

    def close(self) -> None:
        """Close the bar (if any)."""
        self.bar.close()
