"""Hertz kernels against independent closed forms (Johnson 1985, Eqs 4.22-4.23)."""
import numpy as np
from numpy.testing import assert_allclose

from analysis.contact import hertz

R, E, NU = 1.0e-3, 69.6e9, 0.2


def test_force_against_textbook_formula_sphere_on_plane():
    overlap = np.logspace(-9, -5, 9)
    expected = 4.0 / 3.0 * E / (1 - NU ** 2) * np.sqrt(R) * overlap ** 1.5
    assert_allclose(hertz.normal_force(overlap, R, E, NU), expected, rtol=1e-14)


def test_equal_spheres_each_deform_as_against_a_plane():
    # Two equal grains at total overlap 2d carry the same force as one grain pressed d into a rigid plane.
    overlap = np.logspace(-9, -5, 9)
    assert_allclose(hertz.normal_force(2 * overlap, R, E, NU, partner_radius_m=R),
                    hertz.normal_force(overlap, R, E, NU), rtol=1e-13)


def test_inverse_and_stiffness():
    overlap = np.logspace(-10, -4, 13)
    force = hertz.normal_force(overlap, R, E, NU)
    assert_allclose(hertz.overlap_from_force(force, R, E, NU), overlap, rtol=1e-13)
    step = overlap * 1e-6
    numeric = (hertz.normal_force(overlap + step, R, E, NU) - hertz.normal_force(overlap - step, R, E, NU)) / (2 * step)
    assert_allclose(hertz.normal_stiffness(overlap, R, E, NU), numeric, rtol=1e-8)
    # k = 2 E* a (Johnson 1985, Eq. 4.23 differentiated)
    assert_allclose(hertz.normal_stiffness(overlap, R, E, NU),
                    2 * E / (1 - NU ** 2) * hertz.contact_radius(overlap, R), rtol=1e-14)


def test_no_tension():
    assert hertz.normal_force(-1e-6, R, E, NU) == 0.0
    assert hertz.overlap_from_force(-1.0, R, E, NU) == 0.0
