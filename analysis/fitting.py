"""Stress exponents: the least-squares line of log10 K against log10 sigma'.

K0 = A sigma'^n  ->  log10 K0 = log10 A + n log10 sigma'  (Constandinou & Hanley 2022, Section 4).
The slope's standard error and 95 % interval come from ordinary least squares with a
Student-t quantile on n_levels - 2 degrees of freedom (scipy.stats.linregress).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats


@dataclass(frozen=True)
class PowerLawFit:
    """K = prefactor * sigma^exponent fitted in log10-log10 space."""

    exponent: float
    exponent_stderr: float
    exponent_ci95_low: float
    exponent_ci95_high: float
    prefactor: float
    r_squared: float
    n_levels: int


def fit_power_law(effective_stress_pa: ArrayLike, modulus_pa: ArrayLike) -> PowerLawFit:
    """Fit modulus = A * stress^n by least squares on log10 values; needs >= 3 positive points."""
    stress = np.asarray(effective_stress_pa, dtype=float)
    modulus = np.asarray(modulus_pa, dtype=float)
    if stress.shape != modulus.shape or stress.ndim != 1:
        raise ValueError("stress and modulus must be 1-D arrays of equal length")
    if stress.size < 3:
        raise ValueError(f"need at least 3 levels to fit an exponent with an error, got {stress.size}")
    if np.any(stress <= 0) or np.any(modulus <= 0) or not np.all(np.isfinite(stress * modulus)):
        raise ValueError("stress and modulus must be finite and positive")
    result = stats.linregress(np.log10(stress), np.log10(modulus))
    degrees = stress.size - 2
    half_width = stats.t.ppf(0.975, degrees) * result.stderr
    return PowerLawFit(
        exponent=float(result.slope),
        exponent_stderr=float(result.stderr),
        exponent_ci95_low=float(result.slope - half_width),
        exponent_ci95_high=float(result.slope + half_width),
        prefactor=float(10.0 ** result.intercept),
        r_squared=float(result.rvalue ** 2),
        n_levels=int(stress.size),
    )


def local_exponent(effective_stress_pa: ArrayLike, modulus_pa: ArrayLike) -> np.ndarray:
    """d log K / d log sigma between successive levels (length N - 1), for plots of how n drifts."""
    stress = np.log(np.asarray(effective_stress_pa, dtype=float))
    modulus = np.log(np.asarray(modulus_pa, dtype=float))
    return np.diff(modulus) / np.diff(stress)
