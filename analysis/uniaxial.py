"""Analytic reference: one sphere compressed uniaxially between two rigid frictionless walls.

Both walls approach the centre by delta, so the total strain is 2 delta / 2R = delta / R
(Tatara 1991's set-up; Constandinou & Hanley 2022, Géotechnique Letters 12(1) 80-84, uniaxial
verification = Figure 6.3 of Constandinou's 2023 thesis). The wall force is the contact law's
F(delta) against a rigid plane, and the equator expands radially by Tatara's

    U(R) = F (1 + nu) / (pi E R) [1/(2 sqrt 2) - (1 - 2 nu)(1 - 1/sqrt 2)]    (Eq. 6.1)

The two wall contacts are opposite (sin^2 theta = 0), so the lateral-extension coupling adds
nothing to their overlaps: F is the law's force whatever ``law.lateral_extension`` says.
(The paper's FEM gave about twice this U(R) at nu = 0.2 and four times at nu = 0.01; the
package's own FEM, :mod:`fem.uniaxial`, gives an independent check.)
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from analysis.contact import lateral_extension
from analysis.contact.law import ContactLaw

DEFAULT_STRAINS = np.linspace(0.0, 0.05, 51)


def uniaxial_curve(law: ContactLaw, radius_m: float, strains: ArrayLike = DEFAULT_STRAINS) -> dict[str, np.ndarray]:
    """Columns against total strain delta/R: wall force, tangent stiffness and U(R) of the law.

    Keys: ``total_strain`` [-], ``wall_approach_m`` (delta per wall) [m], ``force_n`` [N],
    ``stiffness_n_per_m`` (dF/d delta at one wall) [N/m], ``radial_expansion_m`` (U(R)) [m],
    ``radial_strain`` (U/R) [-].
    """
    strains = np.atleast_1d(np.asarray(strains, dtype=float))
    approach = strains * radius_m
    force = np.asarray(law.normal_force(approach, radius_m), dtype=float)
    expansion = lateral_extension.radial_expansion(force, radius_m, law.young_pa, law.poisson)
    return {
        "total_strain": strains,
        "wall_approach_m": approach,
        "force_n": force,
        "stiffness_n_per_m": np.asarray(law.normal_stiffness(approach, radius_m), dtype=float),
        "radial_expansion_m": expansion,
        "radial_strain": expansion / radius_m,
    }


def hertz_tatara_curves(young_pa: float, poisson: float, radius_m: float,
                        strains: ArrayLike = DEFAULT_STRAINS) -> dict[str, dict[str, np.ndarray]]:
    """The two curves of the paper's uniaxial figure (F and U(R) against strain, Hertz and Tatara),
    plus ``relative_force_difference`` = (F_Tatara - F_Hertz)/F_Tatara (NaN at zero strain)."""
    hertz = uniaxial_curve(ContactLaw("hertz", young_pa, poisson), radius_m, strains)
    tatara = uniaxial_curve(ContactLaw("tatara", young_pa, poisson), radius_m, strains)
    with np.errstate(invalid="ignore", divide="ignore"):
        difference = np.where(tatara["force_n"] > 0,
                              (tatara["force_n"] - hertz["force_n"]) / np.where(tatara["force_n"] > 0,
                                                                                tatara["force_n"], 1.0), np.nan)
    return {"hertz": hertz, "tatara": tatara, "relative_force_difference": difference}
