"""The FEM candidates of docs/fem.md ("Candidates") on one coarse octant level, all at one plate approach.

At sigma' ~ 1 MPa the contact strains are ~1 %, so every material (neo-Hookean, Hencky, Abaqus' Cauchy stress
on the log strain) and both formulations (P2 displacement, P2/P1 mixed) must give the same plate force to a
few 1e-3 at nu = 0.2: they share Hooke's law at small strain and part only at second order. Two orderings are physics,
not tolerances: at a compressive approach J < 1, so the Cauchy-stress law, whose first Piola stress is J times
Hencky's, carries less force than Hencky's; and a mixed formulation, which cannot be stiffer than the
displacement one it relaxes (it releases the volumetric constraint at the quadrature points), does not carry
more force than it; at nu = 0.49 it carries less, by the displacement elements' locking.
"""
from __future__ import annotations

import math

import pytest

from fem import core, isotropic, mesh as fmesh

pytestmark = pytest.mark.fem

RADIUS, SHEAR, TARGET = 1.0e-3, 29.0e9, 1.0e6


def plate_force(material: str, formulation: str, poisson: float) -> float:
    """The full-sphere wall force [N] at the Hertz approach of TARGET, N = 3 mesh."""
    young = 2.0 * SHEAR * (1.0 + poisson)
    approach = isotropic.hertz_approach(TARGET, RADIUS, young, poisson)
    spec = fmesh.contact_sizes(RADIUS, math.sqrt(RADIUS * approach), 3.0)
    saved = core.MATERIAL, core.FORMULATION
    core.MATERIAL, core.FORMULATION = material, formulation
    try:
        model = isotropic.OctantModel(RADIUS, SHEAR, poisson, spec)
        return model.solve(approach, TARGET * RADIUS ** 2).wall_force_n
    finally:
        core.MATERIAL, core.FORMULATION = saved


@pytest.fixture(scope="module")
def forces(fem_cache):
    return {(material, formulation, nu): plate_force(material, formulation, nu)
            for material, formulation, nu in [("neo_hookean", "displacement", 0.2), ("hencky", "displacement", 0.2),
                                              ("cauchy_log_strain", "displacement", 0.2),
                                              ("neo_hookean", "displacement", 0.49), ("neo_hookean", "mixed", 0.49)]}


def test_materials_agree_at_small_strain(forces):
    reference = forces["neo_hookean", "displacement", 0.2]
    for material in ("hencky", "cauchy_log_strain"):
        assert forces[material, "displacement", 0.2] / reference == pytest.approx(1.0, abs=5e-3)


def test_cauchy_stress_law_is_softer_than_hencky_in_compression(forces):
    assert forces["cauchy_log_strain", "displacement", 0.2] < forces["hencky", "displacement", 0.2]


def test_mixed_formulation_relaxes_the_displacement_one_at_nu_049(forces):
    # P2 displacements lock a little at nu = 0.49: on this N = 3 mesh the mixed force is 1.7 % lower (2026-12-22)
    displacement, mixed = forces["neo_hookean", "displacement", 0.49], forces["neo_hookean", "mixed", 0.49]
    assert mixed <= displacement * (1.0 + 1e-6)
    assert mixed / displacement == pytest.approx(1.0, abs=0.03)
