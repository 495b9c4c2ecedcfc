"""Physical constants, SwRI FDM defaults and numerical tolerances of the flight-dynamics model.

Every number the physics uses that is not a property of one aircraft lives here, in one frozen
dataclass :class:`FDMSettings` (fdm-spec §1.1). All values are SI unless the name says otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

__all__ = ["FDMSettings", "DEFAULT_SETTINGS", "DEG", "RPM_TO_RAD_S", "MM"]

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
