"""Linear (Hooke) normal contact calibrated on Hertz at one overlap.

    F = k delta,   k = F_Hertz(delta_c) / delta_c = (4/3) E* sqrt(R* delta_c)     [N/m]

i.e. the secant of Hertz's law (Johnson 1985, Eq. 4.23) through delta_c =
``linear_calibration_overlap_m`` (default 1e-6 m: for a 1 mm quartz-like grain against a wall,
F ~ 3 N, a few hundred kPa of box stress). The force equals Hertz's at delta_c, is larger below
and smaller above it; the tangent stiffness is k everywhere. With a fixed fabric a linear law
gives a stress-independent stiffness (exponent n = 0): the reference case for the exponent fit.
Units: m, Pa, N.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from analysis.contact import hertz

RIGID_PLANE = np.inf
DEFAULT_CALIBRATION_OVERLAP_M = 1.0e-6


def spring_constant(radius_m: ArrayLike, young_pa: ArrayLike, poisson: ArrayLike,
                    partner_radius_m: ArrayLike = RIGID_PLANE,
                    linear_calibration_overlap_m: float = DEFAULT_CALIBRATION_OVERLAP_M) -> np.ndarray:
    """k = (4/3) E* sqrt(R* delta_c) [N/m]."""
    return hertz.force_coefficient(radius_m, young_pa, poisson, partner_radius_m) * np.sqrt(
        linear_calibration_overlap_m)


def normal_force(overlap_m: ArrayLike, radius_m: ArrayLike, young_pa: ArrayLike, poisson: ArrayLike,
                 partner_radius_m: ArrayLike = RIGID_PLANE,
                 linear_calibration_overlap_m: float = DEFAULT_CALIBRATION_OVERLAP_M) -> np.ndarray:
    """F = k delta [N]; zero for delta <= 0."""
    overlap = np.clip(np.asarray(overlap_m, dtype=float), 0.0, None)
    return spring_constant(radius_m, young_pa, poisson, partner_radius_m, linear_calibration_overlap_m) * overlap


def normal_stiffness(overlap_m: ArrayLike, radius_m: ArrayLike, young_pa: ArrayLike, poisson: ArrayLike,
                     partner_radius_m: ArrayLike = RIGID_PLANE,
                     linear_calibration_overlap_m: float = DEFAULT_CALIBRATION_OVERLAP_M) -> np.ndarray:
    """dF/d(delta) = k [N/m] for delta > 0, 0 for delta <= 0."""
    overlap = np.asarray(overlap_m, dtype=float)
    k = spring_constant(radius_m, young_pa, poisson, partner_radius_m, linear_calibration_overlap_m)
    return np.where(overlap > 0, k, 0.0) * np.ones_like(overlap)


def overlap_from_force(force_n: ArrayLike, radius_m: ArrayLike, young_pa: ArrayLike, poisson: ArrayLike,
                       partner_radius_m: ArrayLike = RIGID_PLANE,
                       linear_calibration_overlap_m: float = DEFAULT_CALIBRATION_OVERLAP_M) -> np.ndarray:
    """delta = F / k [m]."""
    force = np.clip(np.asarray(force_n, dtype=float), 0.0, None)
    return force / spring_constant(radius_m, young_pa, poisson, partner_radius_m, linear_calibration_overlap_m)
