"""Axisymmetric uniaxial FEM (coarse mesh) against Tatara's force and the linear-elastic U(R)."""
from __future__ import annotations


import numpy as np
import pytest

from analysis.contact import hertz, tatara
from fem import sphere_series, uniaxial

pytestmark = pytest.mark.fem

RADIUS, SHEAR, NU = 1.0e-3, 29.0e9, 0.2
YOUNG = 2.0 * SHEAR * (1.0 + NU)


@pytest.fixture(scope="module")
def coarse_run(fem_cache):
    spec = uniaxial.uniaxial_mesh_spec(RADIUS, 0.01, 0.05, elements_per_contact_radius=3.0)
    return uniaxial.run_uniaxial(RADIUS, SHEAR, NU, [0.01, 0.03, 0.05], spec)


def test_force_within_two_percent_of_tatara(coarse_run):
    for strain, force in zip(coarse_run.strains, coarse_run.forces_n):
        expected = float(tatara.normal_force(strain * RADIUS, RADIUS, YOUNG, NU))
        assert abs(force / expected - 1.0) < 0.02, (strain, force, expected)


def test_force_above_hertz_and_gap_grows_with_strain(coarse_run):
    # Tatara's extensive term: at equal approach the plate force exceeds Hertz, more so at larger strain.
    ratios = [force / float(hertz.normal_force(strain * RADIUS, RADIUS, YOUNG, NU))
              for strain, force in zip(coarse_run.strains, coarse_run.forces_n)]
    assert ratios[0] > 1.0
    assert np.all(np.diff(ratios) > 0)


def test_equator_displacement_is_the_linear_elastic_one_not_eq_6_1(coarse_run):
    # At 1 % strain the hyperelastic U(R)/F matches the linear point-load series within 1 %,
    # and is about twice the paper's Eq. 6.1 at nu = 0.2.
    force, disp = coarse_run.forces_n[0], coarse_run.equator_displacement_m[0]
    series = sphere_series.equator_displacement(force, RADIUS, YOUNG, NU)
    assert abs(disp / series - 1.0) < 0.01
    assert 1.9 < disp / sphere_series.equation_6_1(force, RADIUS, YOUNG, NU) < 2.2


def test_newton_converged(coarse_run):
    assert all(1 <= its <= 60 for its in coarse_run.newton_iterations)
    assert all(res <= 1e-8 * force for res, force in zip(coarse_run.residual_norms_n, coarse_run.forces_n))
