"""Linear-elastic sphere under diametral loads: the Legendre series and the FEM-based U(F, nu) table."""
from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.contact.lateral_extension import fem_lateral_extension
from analysis.contact.lateral_extension_table import TABLE_PATH, extension_ratio
from fem import sphere_series, uniaxial

pytestmark = pytest.mark.fem

RADIUS, SHEAR = 1.0e-3, 29.0e9


def young(nu):
    return 2.0 * SHEAR * (1.0 + nu)


def test_mode_zero_is_uniform_dilatation():
    # A uniform pressure p (A_0 = -p) compresses the sphere by u = -p R / (3K), K = lambda + 2G/3.
    nu = 0.3
    lam = 2 * SHEAR * nu / (1 - 2 * nu)
    assert math.isclose(sphere_series.mode_response(0, SHEAR, lam), 1.0 / (3 * lam + 2 * SHEAR))


def test_hertz_caps_converge_to_point_load_limit():
    for nu in (0.01, 0.2, 0.49):
        point = sphere_series.equator_displacement(1.0, RADIUS, young(nu), nu)
        caps = [sphere_series.equator_displacement(1.0, RADIUS, young(nu), nu, contact_radius_m=a * RADIUS)
                for a in (0.1, 0.03, 0.01)]
        errors = [abs(c / point - 1.0) for c in caps]
        assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-3


def test_series_is_about_2x_and_4x_eq_6_1():
    # The paper's FEM overestimated Eq. 6.1 about twofold at nu = 0.2 and fourfold at nu = 0.01.
    ratio = {nu: sphere_series.equator_displacement(1.0, RADIUS, young(nu), nu)
             / sphere_series.equation_6_1(1.0, RADIUS, young(nu), nu) for nu in (0.01, 0.2)}
    assert 1.9 < ratio[0.2] < 2.2
    assert 4.0 < ratio[0.01] < 4.7


def test_linear_traction_fem_matches_series(fem_cache):
    nu, a = 0.2, 0.1 * RADIUS
    fem_run = uniaxial.run_linear_traction(RADIUS, SHEAR, nu, 1.0, a, elements_per_contact_radius=4.0)
    per_force = fem_run["equator_displacement_m"] / fem_run["applied_force_n"]
    series = sphere_series.equator_displacement(1.0, RADIUS, young(nu), nu, contact_radius_m=a)
    assert abs(per_force / series - 1.0) < 2e-3


def test_table_loader_signature_and_limits():
    if not TABLE_PATH.exists():
        pytest.skip("reference/fem_package/fem_lateral_extension_table.csv not generated yet")
    nu = 0.2
    small = 1e-3  # N: F/(E R^2) ~ 1e-5
    u = fem_lateral_extension(small, RADIUS, young(nu), nu)
    assert abs(u / sphere_series.equator_displacement(small, RADIUS, young(nu), nu) - 1.0) < 2e-3
    forces = np.array([1.0, 10.0, 100.0])
    values = fem_lateral_extension(forces, RADIUS, young(nu), nu)
    assert values.shape == forces.shape and np.all(np.diff(values) > 0)
    between = extension_ratio(1e-4, 0.25)
    assert min(extension_ratio(1e-4, 0.2), extension_ratio(1e-4, 0.3)) <= between <= max(
        extension_ratio(1e-4, 0.2), extension_ratio(1e-4, 0.3))
