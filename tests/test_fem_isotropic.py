"""One isotropic (six-plate, octant) FEM level on a coarse mesh against the analytic estimate.

Estimate: Tatara's pair law with the linear-elastic lateral extension of the four perpendicular
plates superposed, delta = delta_Tatara(F) - 2 U(F) (fem.analytic). Tolerance 2.5 % on F and
4 % on K0 at sigma' = 1 MPa: the axisymmetric FEM already sits 1.2-1.4 % below Tatara's force
(tests/test_fem_uniaxial.py), the coarse N = 3 mesh adds a few 0.1 %, and superposing
linear U on the nonlinear contacts is itself only first-order (the estimate and the converged
FEM part by ~1 % in F and ~2.5 % in K0 at 10 MPa; K0, a derivative, is more sensitive).
"""
from __future__ import annotations


import pytest

from fem import analytic, isotropic

pytestmark = pytest.mark.fem

RADIUS, SHEAR, NU, TARGET = 1.0e-3, 29.0e9, 0.2, 1.0e6
YOUNG = 2.0 * SHEAR * (1.0 + NU)


@pytest.fixture(scope="module")
def level(fem_cache):
    return isotropic.run_level(RADIUS, SHEAR, NU, TARGET, elements_per_contact_radius=3.0)


def test_force_and_modulus_match_tatara_plus_lateral_extension(level):
    force = analytic.force_at_approach(level.wall_approach_m, RADIUS, YOUNG, NU, "series")
    modulus = analytic.bulk_modulus(level.wall_approach_m, RADIUS, YOUNG, NU, "series")
    assert abs(level.wall_force_n / force - 1.0) < 0.025
    assert abs(level.bulk_modulus_pa / modulus - 1.0) < 0.04


def test_lateral_extension_stiffens_the_grain(level):
    # Without the perpendicular plates' push-out the same approach gives less force and a softer grain.
    assert level.wall_force_n > analytic.force_at_approach(level.wall_approach_m, RADIUS, YOUNG, NU, "none")
    assert level.bulk_modulus_pa > analytic.bulk_modulus(level.wall_approach_m, RADIUS, YOUNG, NU, "none")


def test_octant_symmetry_and_stress_definition(level):
    forces = level.state.plate_forces_n
    # the three plates carry the same load up to the unstructured mesh (each pole meshed differently)
    assert max(forces) / min(forces) - 1.0 < 1e-2
    side = 2.0 * (RADIUS - level.wall_approach_m)
    assert abs(level.effective_stress_pa - level.wall_force_n / side ** 2) < 1e-9 * level.effective_stress_pa
    assert abs(level.effective_stress_pa / TARGET - 1.0) < 0.1  # the Hertz aim lands near the target


def test_tangent_matches_secant_probe(fem_cache):
    # The exact tangent of the discrete problem vs two displacement probes delta(1 -+ 1 %).
    tangent = isotropic.run_level(RADIUS, SHEAR, NU, 1.0e7, elements_per_contact_radius=3.0)
    secant = isotropic.run_level(RADIUS, SHEAR, NU, 1.0e7, elements_per_contact_radius=3.0, probe_approach=0.01)
    assert abs(tangent.bulk_modulus_pa / secant.bulk_modulus_pa - 1.0) < 2e-3
