"""Physical constants, SwRI FDM defaults and numerical tolerances of the flight-dynamics model.

Every number the physics uses that is not a property of one aircraft lives here: the FDM's
constants and tolerances in one frozen dataclass :class:`FDMSettings` (fdm-spec §1.1), and the
fast trim solver's constants in one record :class:`FastSolverSettings`, read by name by the
Python orchestration (:mod:`.trim`), the compiled kernel (:mod:`._kernels`) and the numpy
oracle (:mod:`.oracle`). All values are SI unless the name says otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import NamedTuple

__all__ = ["FDMSettings", "DEFAULT_SETTINGS", "FastSolverSettings", "FAST_SOLVER", "DEG", "RPM_TO_RAD_S", "MM"]

#: One degree [rad].
DEG = math.pi / 180.0
#: One revolution per minute [rad/s].
RPM_TO_RAD_S = 2.0 * math.pi / 60.0
#: One millimetre [m] (the SwRI namelist and the CAD frame use mm).
MM = 1e-3


@dataclass(frozen=True)
class FDMSettings:
    """Constants and tolerances of the SwRI-compatible flight-dynamics model.

    Parameters
    ----------
    gravity
        Gravitational acceleration; the FDM uses 9.80, not 9.81 [m/s^2].
    air_density
        Constant air density, no altitude model [kg/m^3].
    ct_scale, cp_scale
        Factors applied to every propeller table ("Michael's multiplier") [-].
    esc_efficiency
        Default ESC efficiency; battery current = motor current / efficiency [-].
    usable_capacity_fraction
        Fraction of the battery capacity counted for the flight time [-].
    acceleration_tolerance
        A state is trimmed when max(|U̇|,|V̇|,|Ẇ|,|Ṗ|,|Q̇|,|Ṙ|) is at most this [m/s^2 | rad/s^2].
    residual_weights
        (w1, w2, w3): weights of the linear accelerations, angular accelerations and of
        sqrt(motor power) in the trim residual vector [-].
    out_of_bounds_cost
        Residual value given to every entry when an unknown leaves its bounds [-].
    wing_delta_max_deg, wing_delta_min_deg
        Aileron deflection range mapped from uc = 1 and uc = 0 [deg].
    wing_tau_a
        Flap effectiveness: the effective angle of attack grows by tau_a * delta [-].
    wing_cd_flat_plate
        Flat-plate drag coefficient C_Dfp of post-stall wings [-].
    speeds_m_s
        Forward speeds of a trim sweep (integers 0..50) [m/s].
    turn_radii_m
        The two turning-pass radii; positive is clockwise seen from above [m].
    max_pitch_rad, max_roll_rad
        Bounds of the pitch and roll unknowns [rad].
    rotating_drag_points
        Under body rates (turning passes) evaluate the body drag at two half-area points
        r_fuse ± (radii of gyration √(I_ii/m)), as the SwRI example's printed turn trims show
        (True, default); False: one point at r_fuse (the earlier model) [-].
    """

    gravity: float = 9.80
    air_density: float = 1.225
    ct_scale: float = 0.9
    cp_scale: float = 1.1
    esc_efficiency: float = 0.95
    usable_capacity_fraction: float = 0.8
    acceleration_tolerance: float = 0.01
    residual_weights: tuple = (1.0, 1.0, 1e-4)
    out_of_bounds_cost: float = 1e7
    wing_delta_max_deg: float = 25.0
    wing_delta_min_deg: float = -25.0
    wing_tau_a: float = 0.4
    wing_cd_flat_plate: float = 1.0
    speeds_m_s: tuple = field(default_factory=lambda: tuple(range(51)))
    turn_radii_m: tuple = (500.0, -300.0)
    max_pitch_rad: float = math.pi / 2
    max_roll_rad: float = math.pi / 2
    rotating_drag_points: bool = True

    def __post_init__(self):
        for name in ("gravity", "air_density", "ct_scale", "cp_scale", "acceleration_tolerance"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"FDMSettings.{name} must be a positive number, got {value!r}")
        if not 0 < self.esc_efficiency <= 1:
            raise ValueError(f"FDMSettings.esc_efficiency must be in (0, 1], got {self.esc_efficiency!r}")
        if not 0 < self.usable_capacity_fraction <= 1:
            raise ValueError(
                "FDMSettings.usable_capacity_fraction must be in (0, 1], "
                f"got {self.usable_capacity_fraction!r}"
            )
        if len(self.residual_weights) != 3:
            raise ValueError(f"FDMSettings.residual_weights must have 3 entries, got {self.residual_weights!r}")
        if len(self.turn_radii_m) != 2 or any(r == 0 for r in self.turn_radii_m):
            raise ValueError(f"FDMSettings.turn_radii_m must be two non-zero radii, got {self.turn_radii_m!r}")

    def replaced(self, **changes) -> "FDMSettings":
        """Return a copy with some fields changed (``dataclasses.replace``)."""
        return replace(self, **changes)


#: The SwRI FDM defaults as used for AircraftVerse.
DEFAULT_SETTINGS = FDMSettings()


class FastSolverSettings(NamedTuple):
    """Constants of the fast trim solver (:mod:`.trim`), defined once.

    A ``NamedTuple`` so that the compiled kernel (numba nopython mode) reads the same record by
    name as the Python rounds and the numpy oracle. Units: accelerations in [m/s^2 | rad/s^2];
    everything else is dimensionless unless the name says otherwise.

    Attributes
    ----------
    surface_weight
        Weight of ``(uc − 0.5)`` of every channel in the residuals: the pull towards the
        original's start point [-].
    power_offset_W
        Added to every motor power under the square root of the power residual, so that √P is
        differentiable at 0 (the minimiser of Σz² is unchanged) [W].
    attitude_step_rad
        Forward-difference step of the attitude (θ, φ) columns of the Jacobian [rad].
    newton_cold, newton_warm
        Motor-speed Newton steps from the quadratic start, and from the previous iterate's
        speeds [-].
    first_iterations, later_iterations
        LM iteration limit of the first round, and of the rounds after it (starts from
        neighbouring trims, restarts, smoothing, limit round) [-].
    lambda_start, lambda_down, lambda_up, lambda_min
        Levenberg–Marquardt damping: start value (also after a release), factor on an accepted
        step, factor on a rejected step, lower bound [-].
    lambda_stalled, lambda_stuck
        A start stops when λ exceeds ``lambda_stalled``; near a trim (max |acc| ≤
        ``done_fraction``·tolerance) already when a step is rejected with λ above
        ``lambda_stuck`` [-].
    damping_floor
        Relative floor of the damped diagonal: ``λ·(A_ii + damping_floor·(1 + max A_ii))`` [-].
    bound_tol
        A variable this close to a bound, pushed outwards by the gradient, is held fixed [-].
    min_predicted_gain
        A start at a local minimum stops when the linear model predicts less than this fraction
        of the cost as gain [-].
    settle_gain
        A trimmed start stops when one step lowers its cost by less than this fraction [-].
    done_fraction
        See ``lambda_stuck`` [-].
    hopeless_gain, hopeless_after
        Far from a trim, a start is abandoned after ``hopeless_after`` consecutive iterations
        that each gain less than ``hopeless_gain`` of the cost [-].
    soc_acc
        Rejected steps from a point with max |acc| at most this get the second-order
        correction [m/s^2 | rad/s^2].
    soc_regularisation
        Relative Tikhonov term of the correction's 6×6 normal equations [-].
    release_acc
        A start that stops short of a trim with max |acc| below this drops the pull towards
        uc = 0.5 [m/s^2 | rad/s^2].
    release_factor
        ... and its accelerations over tolerance are weighted up by this factor [-].
    limit_weight
        Weight of the motor-current hinge residual of the limit round [-].
    limit_margin
        The hinge starts at this fraction of the motor-current limit min(I_max, P_max/V_batt) [-].
    smooth_same_branch
        The smoothing round skips a neighbour's trim closer than this (max-norm) to a speed's
        own [-, rad].
    restart_window_m_s
        Restarts at every open speed at most this far from a trimmed one (when there is one) [m/s].
    restart_stride
        ... and at every ``restart_stride``-th open speed farther out [-].
    minimax_acc
        Open speeds next to a trim whose best max |acc| is below this get the minimax round
        [m/s^2 | rad/s^2].
    minimax_iterations
        Iterations of the minimax round [-].
    minimax_trust
        Initial trust region of the minimax round's steps (halved on a rejected step) [-, rad].
    canonical_weight, canonical_damping
        The canonical round's projection steps (:mod:`._canonical`): Levenberg–Marquardt damping
        μ = ``canonical_damping``·|c|·max diag(JᵀJ), at least 1/``canonical_weight`` [-].
    canonical_margin
        The current hinge of the projection starts at this fraction of the motor-current limit
        min(I_max, P_max/V_batt) [-].
    canonical_trust, canonical_iterations, canonical_give_up
        Largest step (max-norm; quartered after a step that does not lower |c|), the step limit
        of one projection, and the step after which a projection that is still no trim stops
        [-, rad].
    canonical_step, canonical_residual
        A projection has converged when its step (max-norm) is below ``canonical_step`` or every
        constraint residual is below ``canonical_residual`` [-, rad | m/s^2, rad/s^2].
    canonical_chain_acc
        The next speed of a pass starts from a canonical trim only if its accelerations are within
        this (on the trim manifold, not a least-squares point of saturated controls) [m/s^2 | rad/s^2].
    canonical_off
        A control channel the projection leaves at or below this is set to 0 (a motor at uc = 0 is
        off; at any uc > 0 it draws its idle current) [-].
    """

    surface_weight: float = 2e-2
    power_offset_W: float = 1.0
    attitude_step_rad: float = 1e-6
    newton_cold: int = 8
    newton_warm: int = 2
    first_iterations: int = 40
    later_iterations: int = 20
    lambda_start: float = 1e-3
    lambda_down: float = 0.2
    lambda_up: float = 10.0
    lambda_min: float = 1e-12
    lambda_stalled: float = 1e8
    lambda_stuck: float = 1e3
    damping_floor: float = 1e-9
    bound_tol: float = 1e-12
    min_predicted_gain: float = 1e-12
    settle_gain: float = 1e-4
    done_fraction: float = 0.05
    hopeless_gain: float = 0.02
    hopeless_after: int = 3
    soc_acc: float = 0.1
    soc_regularisation: float = 1e-12
    release_acc: float = 2.0
    release_factor: float = 4.0
    limit_weight: float = 1.0
    limit_margin: float = 0.98
    smooth_same_branch: float = 0.05
    restart_window_m_s: float = 5.0
    restart_stride: int = 4
    minimax_acc: float = 0.1
    minimax_iterations: int = 6
    minimax_trust: float = 0.05
    canonical_weight: float = 1e8
    canonical_damping: float = 0.03
    canonical_margin: float = 0.999
    canonical_trust: float = 0.2
    canonical_iterations: int = 400
    canonical_give_up: int = 100
    canonical_step: float = 1e-13
    canonical_residual: float = 1e-8
    canonical_off: float = 1e-6
    canonical_chain_acc: float = 1e-6


#: The fast solver's constants (one record for the rounds, the compiled kernel and the oracle).
FAST_SOLVER = FastSolverSettings()
