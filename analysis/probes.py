"""Numerical trust in a probe measurement of K0, and validity of the laws at the strains reached.

K0 = (sigma+ - sigma-) / ln(V- / V+) subtracts nearly equal numbers when the probe size Delta is
small. With machine epsilon eps of the build, each stress and volume carries a relative rounding
error of a few eps, and each contact force a law residual r (|F_yade/F_law - 1|), so

    |dK/K| <~ eps (|sigma+| + |sigma-|)/|sigma+ - sigma-| + 12 eps/|ln(V-/V+)| + r/Delta_eff

(the volume ratio of two products of three sides: ~6 eps each; Delta_eff = |sigma+ - sigma-|/(|sigma+| + |sigma-|)).
When that bound passes ``numerics``' tolerance the run warns and names a higher-precision build.
"""
from __future__ import annotations

SMALL_STRAIN_LIMIT = 0.05
"""delta/R beyond which Hertz and Tatara are not trusted (Constandinou & Hanley 2022 compare them with FEM up to 5 %)."""


def machine_epsilon(precision_bits: int) -> float:
    """Unit roundoff 2^(1 - p) of a binary floating type with p significand bits."""
    return 2.0 ** (1 - precision_bits)


def modulus_relative_uncertainty(stress_low_pa: float, stress_high_pa: float, volumetric_strain: float,
                                 epsilon: float, law_residual: float = 0.0) -> float:
    """Upper estimate of |dK0/K0| from rounding and the law residual (see module docstring)."""
    stress_sum = abs(stress_low_pa) + abs(stress_high_pa)
    stress_step = abs(stress_high_pa - stress_low_pa)
    if stress_step == 0.0 or volumetric_strain == 0.0:
        return float("inf")
    return (epsilon * stress_sum / stress_step + 12.0 * epsilon / abs(volumetric_strain)
            + law_residual * stress_sum / stress_step)


def strain_warning(wall_approach_m: float, radius_m: float, law_label: str) -> str | None:
    """A warning when a contact's strain delta/R passes the validity range of the smooth laws."""
    strain = wall_approach_m / radius_m
    if strain <= SMALL_STRAIN_LIMIT:
        return None
    return (f"overlap strain delta/R = {strain:.3f} exceeds {SMALL_STRAIN_LIMIT:.2f}: law '{law_label}' "
            f"(Hertz/Tatara small-strain theory) is outside its validity range here")
