"""The trim family: how far a trimmed quantity can vary over all valid trims at one speed.

An aircraft with more control channels than the six balance equations (AircraftVerse design_10
and design_12: ten rotor channels, two wing channels and θ) does not have *one* trim at a speed
but a family of them, and the original FDM's simplex stops at an arbitrary member. Two members
of design_12's hover family within the motor limits draw 143 A and 369 A. A single reference
row of such a design can therefore only be checked for membership: is its value inside the
range this module computes? :func:`trim_range` bounds a quantity (battery current or total
motor power) over the valid trims at one speed: converged, every motor current within
min(I_max, P_max/V_batt), every wing load within its maximum, as the warning rules of
fdm-spec §1.8 require.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Optional

import numpy as np

from .trim import TrimProblem, solve_pass

__all__ = ["TrimRange", "trim_range", "trim_ranges"]

Quantity = Literal["current", "power"]


@dataclass(frozen=True)
class TrimRange:
    """Bounds of a quantity over the valid trims at one speed.

    Attributes
    ----------
    speed_m_s
        Forward speed [m/s].
    quantity
        ``"current"`` (battery current, trims column 7) [A] or ``"power"`` (total motor power,
        column 8) [W].
    low, high
        The smallest and largest value found (None when no valid trim was found).
    y_low, y_high
        The trims ``[uc..., θ(, φ)]`` that reach them.
    """

    speed_m_s: float
    quantity: str
    low: Optional[float]
    high: Optional[float]
    y_low: Optional[np.ndarray]
    y_high: Optional[np.ndarray]

    @property
    def width(self) -> float:
        """high − low (0 for a unique trim; NaN without a valid trim)."""
        return float("nan") if self.low is None else self.high - self.low

    def contains(self, value: float, rel: float = 0.0) -> bool:
        """Whether value lies in [low, high], widened by ``rel`` of the value."""
        if self.low is None:
            return False
        slack = abs(value) * rel
        return self.low - slack <= value <= self.high + slack


def trim_range(model, speed_m_s: float = 0.0, *, quantity: Quantity = "current", radius_m: Optional[float] = None,
               samples: int = 256, seed: int = 0, polish: bool = True) -> TrimRange:
    """Bound ``quantity`` (``"current"``: battery current, or ``"power"``: total motor power) over
    the valid trims of ``model`` at one speed; see :func:`trim_ranges` for the method and the
    other parameters."""
    return trim_ranges(model, speed_m_s, quantities=(quantity,), radius_m=radius_m, samples=samples, seed=seed,
                       polish=polish)[quantity]


def trim_ranges(model, speed_m_s: float = 0.0, *, quantities=("current", "power"), radius_m: Optional[float] = None,
                samples: int = 256, seed: int = 0, polish: bool = True) -> dict:
    """Bound each of ``quantities`` over the valid trims of ``model`` at one speed (one sampling).

    The family is sampled by running the fast solver's Levenberg–Marquardt from ``samples``
    seeded uniform random starts (plus the fast solver's own trim); the valid trims among the
    results (max |acc| ≤ tolerance, motor currents and wing loads within their limits) give
    the range, and with ``polish`` SLSQP (scipy) pushes the lowest and highest sample further
    along the family (accelerations as equality constraints, the limits as inequalities; kept
    only when the result is still a valid trim). A sampled range is a lower bound on the
    family's true extent.

    Parameters
    ----------
    model
        :class:`~aircraftverse.physics.model.AircraftModel`.
    speed_m_s
        Forward speed [m/s].
    quantities
        Any of ``"current"`` (battery current) and ``"power"`` (total motor power).
    radius_m
        Turn radius for a turning trim, None for straight flight [m].
    samples, seed
        Number of random starts and their seed.
    polish
        Refine the extremes with SLSQP.

    Returns
    -------
    dict
        quantity → :class:`TrimRange`.
    """
    for quantity in quantities:
        if quantity not in ("current", "power"):
            raise ValueError(f"quantity must be 'current' or 'power', got {quantity!r}")
    speed = float(speed_m_s)
    problem = TrimProblem(model, radius_m)
    dyn = problem.dyn
    rng = np.random.default_rng(seed)
    y_fast = solve_pass(model, np.array([speed]), radius_m=radius_m).y
    y0 = np.vstack([y_fast, problem.lo + (problem.hi - problem.lo) * rng.random((samples, problem.n))])
    y = problem.lm(y0, np.full(y0.shape[0], speed), max_iter=60).y

    def evaluate(yy):
        yy = np.clip(np.atleast_2d(yy), problem.lo, problem.hi)
        return problem.state(yy, np.full(yy.shape[0], speed))

    def margins(out):
        g = 1.0 - out.motor_current_A / problem.current_limit_A
        if dyn.n_wings:
            g = np.hstack([g, 1.0 - out.wing_load_N / dyn.wing_max_load_N])
        return g

    def valid(out):
        return (np.abs(out.acc).max(axis=1) <= problem.tol) & (margins(out).min(axis=1) >= 0.0)

    out = evaluate(y)
    ok = valid(out)
    ranges = {}
    for quantity in quantities:
        def values(o, quantity=quantity):
            return o.battery_current_A.sum(axis=1) if quantity == "current" else o.total_power_W

        if not ok.any():
            ranges[quantity] = TrimRange(speed, quantity, None, None, None, None)
            continue
        v = values(out)[ok]
        lo_y, hi_y = y[ok][np.argmin(v)], y[ok][np.argmax(v)]
        if polish:
            lo_y = _polish(problem, lo_y, 1.0, evaluate, values, margins, valid)
            hi_y = _polish(problem, hi_y, -1.0, evaluate, values, margins, valid)
        ranges[quantity] = TrimRange(speed, quantity, float(values(evaluate(lo_y))[0]),
                                     float(values(evaluate(hi_y))[0]), lo_y, hi_y)
    return ranges


def _polish(problem, y0, sign, evaluate, values, margins, valid):
    """SLSQP from a valid trim y0 towards lower (sign 1) or higher (−1) values; y0 if it fails."""
    from scipy.optimize import minimize

    scale = abs(float(values(evaluate(y0))[0])) or 1.0
    res = minimize(lambda y: sign * float(values(evaluate(y))[0]) / scale, y0, method="SLSQP",
                   bounds=list(zip(problem.lo, problem.hi)),
                   constraints=[{"type": "eq", "fun": lambda y: evaluate(y).acc[0]},
                                {"type": "ineq", "fun": lambda y: margins(evaluate(y))[0] - 1e-4}],
                   options={"maxiter": 200, "ftol": 1e-10})
    y = np.clip(res.x, problem.lo, problem.hi)
    out = evaluate(y)
    if valid(out)[0] and sign * values(out)[0] < sign * values(evaluate(y0))[0]:
        return y
    return y0
