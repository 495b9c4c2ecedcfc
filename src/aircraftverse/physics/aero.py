"""Wing and body aerodynamics of the SwRI FDM (fdm-spec §1.3–1.4), vectorised over cases.

* :func:`wing_coefficients` — Stevens' ``CLDwing``: linear lift up to C_Lmax / C_Lmin, a linear
  fall to zero lift at ±90° with growing separation drag, flat-plate behaviour beyond ±90°, and
  ``C_D = C_D0 + k·C_L² + C_Dsep``.
* :func:`body_drag` — one quadratic drag area per body axis, acting at the drag centre.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _libm as libm

__all__ = ["wing_coefficients", "body_drag"]

_HALF_PI = 0.5 * math.pi


def wing_coefficients(alpha, a, cl0, cl_max, cl_min, cd0, k, cd_fp):
    """Lift and drag coefficients of one wing segment at angle of attack ``alpha``.

    Parameters
    ----------
    alpha
        float or array, angle of attack, any value (wrapped to (−π, π]) [rad].
    a
        Lift-curve slope [1/rad].
    cl0, cl_max, cl_min
        Zero-angle, maximum and minimum linear-range lift coefficients [-].
    cd0, k
        Zero-lift drag and induced-drag factor [-].
    cd_fp
        Flat-plate drag coefficient C_Dfp [-].

    Returns
    -------
    (cl, cd)
        Arrays of the broadcast shape [-].

    Examples
    --------
    >>> cl, cd = wing_coefficients(0.1, 5.787, 0.0, 1.53, -1.53, 0.0083, 0.0605, 1.0)
    >>> round(float(cl), 4), round(float(cd), 5)
    (0.5787, 0.02856)
    """
    alpha = np.asarray(alpha, dtype=float)
    al = libm.arctan2(np.sin(alpha), np.cos(alpha))  # wrap
    a_max = (cl_max - cl0) / a
    a_min = (cl_min - cl0) / a
    lin = cl0 + a * al
    up = cl_max * (_HALF_PI - al) / (_HALF_PI - a_max)
    up_sep = cd_fp * (al - a_max) / (_HALF_PI - a_max)
    dn = cl_min * (al + _HALF_PI) / (a_min + _HALF_PI)
    dn_sep = cd_fp * (a_min - al) / (a_min + _HALF_PI)
    fp = cd_fp * np.sin(2.0 * al)
    fp_sep = cd_fp * 0.5 * (1.0 - np.cos(2.0 * al))
    beyond = np.abs(al) > _HALF_PI
    cl = np.where(beyond, fp, np.where(al > a_max, up, np.where(al < a_min, dn, lin)))
    sep = np.where(beyond, fp_sep, np.where(al > a_max, up_sep, np.where(al < a_min, dn_sep, 0.0)))
    cd = cd0 + k * cl * cl + sep
    return cl, cd


def body_drag(v_body, areas, rho):
    """Axis-wise quadratic body drag ``F = −½ρ·(X·|U|U, Y·|V|V, Z·|W|W)``.

    Parameters
    ----------
    v_body
        (B, 3) float air-relative velocity in body axes [m/s].
    areas
        (3,) float drag areas (X_fuseuu, Y_fusevv, Z_fuseww) [m^2].
    rho
        Air density [kg/m^3].

    Returns
    -------
    (B, 3) float
        Drag force in body axes [N].

    Examples
    --------
    >>> body_drag(np.array([[10.0, 0.0, -2.0]]), np.array([0.05, 0.1, 0.2]), 1.225).round(3).tolist()
    [[-3.062, -0.0, 0.49]]
    """
    v = np.asarray(v_body, dtype=float)
    return -0.5 * rho * areas * np.abs(v) * v
