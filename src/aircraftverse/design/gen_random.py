"""Random primitives of the design generator (spec §2.7): a buffered stream and small distributions.

The original generator (Scala ``DefaultUAV2Generator``) uses three primitives, reproduced here:

* ``uniform(a, b)``: continuous U[a, b) → :class:`Uniform`;
* ``uniformPick(x1, …, xn)``: equiprobable discrete choice → :class:`UniformChoice`;
* ``categoricalPick((p1, x1), …, (pn, xn))``: draw r ~ U[0, 1), walk the list subtracting p_i and
  return the first x_i with r < p_i; **the last option takes all the remaining mass**, so weights
  that do not sum to one are silently moved onto the last option → :class:`Categorical`.

A distribution is a frozen dataclass with ``sample(stream)`` and ``support()`` (the closed range of
values it can return, for range checks). An option of a :class:`Categorical` may itself be a
distribution (a mixture, e.g. "0.7 → −90°; 0.3 → U(−135°, 135°)"); any other option is returned
as it is.

All randomness comes from one :class:`RandomStream`, a thin buffer over a
:class:`numpy.random.Generator` (numpy's scalar calls cost ~0.5 µs each, a block of 64 costs about
the same as two of them), so a draw is reproducible from the generator's seed alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, Sequence, runtime_checkable

import numpy as np

__all__ = [
    "Categorical",
    "Constant",
    "Distribution",
    "RandomStream",
    "Uniform",
    "UniformChoice",
    "categorical_pick",
]

_BLOCK = 64


class RandomStream:
    """Uniform U[0, 1) doubles drawn in blocks from a :class:`numpy.random.Generator`.

    Parameters
    ----------
    rng
        The source generator; the stream is fully determined by its state.
    block
        How many doubles to draw at a time [-]; changing it does not change the values returned.

    Examples
    --------
    >>> s = RandomStream(np.random.default_rng(0))
    >>> 0.0 <= s.random() < 1.0
    True
    """

    __slots__ = ("rng", "_buf", "_i", "_block", "site")

    def __init__(self, rng: np.random.Generator, block: int = _BLOCK):
        self.rng = rng
        self._block = int(block)
        self._buf: list[float] = []
        self._i = 0
        #: what the next draws decide (``"Wing.span"``, ``"hub"``, …), set by the generator before each decision;
        #: a stream that records or steers the draws (the generative model's) reads it, this one ignores it
        self.site = ""

    def attempt(self) -> None:
        """A new draw of the tree begins (rejection sampling redraws): a no-op here; a stream that records or
        steers the draws starts its record over."""

    def random(self) -> float:
        """The next U[0, 1) double."""
        i = self._i
        if i >= len(self._buf):
            self._buf = self.rng.random(self._block).tolist()
            i = 0
        self._i = i + 1
        return self._buf[i]

    def uniform(self, low: float, high: float) -> float:
        """A U[low, high) double (``low + (high - low) * r``)."""
        return low + (high - low) * self.random()

    def index(self, n: int) -> int:
        """An equiprobable index in ``range(n)``."""
        j = int(self.random() * n)
        return j if j < n else n - 1

    def pick(self, values: Sequence[Any]) -> Any:
        """An equiprobable element of ``values`` (``uniformPick``)."""
        return values[self.index(len(values))]


def categorical_pick(stream: RandomStream, options: Sequence[tuple[float, Any]]) -> Any:
    """``categoricalPick`` with the original's semantics: the last option takes the remaining mass.

    Parameters
    ----------
    stream
        Source of randomness (one U[0, 1) draw is consumed).
    options
        ``(probability, value)`` pairs, in order [-]. Only the first ``n - 1`` probabilities
        matter; the last option gets ``1 - sum(p_1 … p_{n-1})`` (or nothing if that is ≤ 0).

    Returns
    -------
    The chosen value (not sampled further; see :class:`Categorical` for mixtures).

    Examples
    --------
    Weights (0.2, 0.5) behave as (0.2, 0.8):

    >>> s = RandomStream(np.random.default_rng(1))
    >>> picks = [categorical_pick(s, [(0.2, "a"), (0.5, "b")]) for _ in range(10000)]
    >>> round(picks.count("b") / len(picks), 1)
    0.8
    """
    r = stream.random()
    last = len(options) - 1
    for i, (p, value) in enumerate(options):
        if i == last or r < p:
            return value
        r -= p
    raise ValueError("categorical_pick needs at least one option")


@runtime_checkable
class Distribution(Protocol):
    """What the generator needs of a parameter distribution."""

    def sample(self, stream: RandomStream) -> Any:
        """Draw one value."""

    def support(self) -> tuple[Any, Any]:
        """The smallest and largest value ``sample`` can return (for numbers) [same unit]."""


@dataclass(frozen=True)
class Constant:
    """Always ``value`` (consumes no randomness)."""

    value: Any

    def sample(self, stream: RandomStream) -> Any:
        """Return ``value``."""
        return self.value

    def support(self) -> tuple[Any, Any]:
        """``(value, value)``."""
        return (self.value, self.value)


@dataclass(frozen=True)
class Uniform:
    """Continuous U[low, high) (the original's ``uniform(a, b)``)."""

    low: float
    high: float

    def __post_init__(self):
        if not (float(self.low) <= float(self.high)):
            raise ValueError(f"Uniform needs low <= high, got low={self.low!r}, high={self.high!r}")

    def sample(self, stream: RandomStream) -> float:
        """Draw ``low + (high - low) * r``."""
        return self.low + (self.high - self.low) * stream.random()

    def support(self) -> tuple[float, float]:
        """``(low, high)``."""
        return (self.low, self.high)


@dataclass(frozen=True)
class UniformChoice:
    """Equiprobable choice among ``values`` (the original's ``uniformPick``)."""

    values: tuple

    def __post_init__(self):
        object.__setattr__(self, "values", tuple(self.values))
        if not self.values:
            raise ValueError("UniformChoice needs at least one value, got an empty sequence")

    def sample(self, stream: RandomStream) -> Any:
        """Draw one of ``values``."""
        return self.values[stream.index(len(self.values))]

    def support(self) -> tuple[Any, Any]:
        """``(min(values), max(values))`` (for orderable values)."""
        return (min(self.values), max(self.values))


@dataclass(frozen=True)
class Categorical:
    """``categoricalPick`` over options that may themselves be distributions (a mixture).

    Parameters
    ----------
    options
        ``(probability, value_or_distribution)`` pairs. The last option takes the remaining mass
        (see :func:`categorical_pick`); a chosen option that is a :class:`Distribution` is sampled.

    Examples
    --------
    The bend angle of spec §2.7, "0.7 → −90; 0.3 → U(−135, 135)":

    >>> bend = Categorical(((0.7, -90.0), (0.3, Uniform(-135.0, 135.0))))
    >>> bend.support()
    (-135.0, 135.0)
    """

    options: tuple

    def __post_init__(self):
        opts = tuple((float(p), v) for p, v in self.options)
        if not opts:
            raise ValueError("Categorical needs at least one (probability, value) option")
        for p, _ in opts:
            if not 0.0 <= p <= 1.0:
                raise ValueError(f"Categorical probabilities must lie in [0, 1], got {p!r} in {self.options!r}")
        object.__setattr__(self, "options", opts)

    def sample(self, stream: RandomStream) -> Any:
        """Pick an option (last takes the remaining mass) and sample it if it is a distribution."""
        value = categorical_pick(stream, self.options)
        return value.sample(stream) if _is_dist(value) else value

    def effective_probabilities(self) -> tuple[float, ...]:
        """The probability each option is actually picked with (last = remaining mass) [-]."""
        out, left = [], 1.0
        for i, (p, _) in enumerate(self.options):
            q = left if i == len(self.options) - 1 else min(p, left)
            q = max(q, 0.0)
            out.append(q)
            left -= q
        return tuple(out)

    def support(self) -> tuple[Any, Any]:
        """Smallest and largest value over the options that can be picked."""
        lows, highs = [], []
        for q, (_, v) in zip(self.effective_probabilities(), self.options):
            if q <= 0.0:
                continue
            lo, hi = v.support() if _is_dist(v) else (v, v)
            lows.append(lo)
            highs.append(hi)
        return (min(lows), max(highs))


_DIST_TYPES = (Constant, Uniform, UniformChoice, Categorical)


def _is_dist(value) -> bool:
    return isinstance(value, _DIST_TYPES) or (
        not isinstance(value, (str, bytes, int, float, bool)) and isinstance(value, Distribution)
    )
