"""The analytic single-grain reference against closed forms and the published Hertz numbers."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis import single_grain
from analysis.cases import stress_levels
from analysis.contact.law import make_law
from analysis.fitting import fit_power_law, local_exponent
from analysis.reference import published_exponent, read_reference

R, G = 1.0e-3, 29.0e9


def hertz_law(nu):
    return make_law({"base": "hertz"}, 2 * G * (1 + nu), nu)


@pytest.mark.parametrize("nu", [0.01, 0.2, 0.49])
def test_root_solve_against_parametric_closed_form(nu):
    # Parametrise by delta instead: F = K_H delta^1.5, sigma = F/(2R-2delta)^2, K0 = (R-delta)/3 dsigma/ddelta.
    coefficient = 4 / 3 * 2 * G * (1 + nu) / (1 - nu ** 2) * np.sqrt(R)
    delta = np.logspace(-8, np.log10(4e-5), 12)
    force = coefficient * delta ** 1.5
    sigma = force / (2 * R - 2 * delta) ** 2
    dsigma = 1.5 * coefficient * delta ** 0.5 / (4 * (R - delta) ** 2) + force / (2 * (R - delta) ** 3)
    modulus = (R - delta) / 3 * dsigma
    law = hertz_law(nu)
    curve = single_grain.reference_curve(law, sigma, R, probe_relative_size=1e-3)
    assert_allclose(curve["wall_approach_m"], delta, rtol=1e-12)
    assert_allclose(curve["wall_force_n"], force, rtol=1e-12)
    assert_allclose(curve["tangent_bulk_modulus_pa"], modulus, rtol=1e-10)
    # The probe secant differs from the tangent by O(Delta^2) only.
    assert_allclose(curve["bulk_modulus_pa"], modulus, rtol=1e-6)


def test_small_strain_exponent_is_one_third():
    law = hertz_law(0.2)
    stress = np.logspace(-2, 1, 5)  # Pa: overlaps of ~1e-11 m, box strain negligible
    modulus = [single_grain.tangent_bulk_modulus(law, s, R) for s in stress]
    assert_allclose(local_exponent(stress, modulus), 1 / 3, atol=1e-6)


def test_published_wall_displacements_need_fixed_shear_modulus():
    table = read_reference("constandinou_hanley_2022_wall_displacement.csv")
    for row in table.itertuples():
        state = single_grain.grain_state(hertz_law(row.poisson_ratio), row.effective_stress_pa, R)
        # published to 3 significant figures
        assert abs(state.wall_approach_m - row.wall_displacement_m) <= 0.05e-6
        fixed_young = make_law({}, 69.6e9, row.poisson_ratio)
        wrong = single_grain.grain_state(fixed_young, row.effective_stress_pa, R).wall_approach_m
        assert abs(wrong - row.wall_displacement_m) > 1e-6


@pytest.mark.parametrize("nu", [0.01, 0.49])
@pytest.mark.parametrize("stress_range", [(1e5, 1e8), (5e7, 2e8)])
def test_published_hertz_exponents_on_the_study_grid(nu, stress_range):
    levels = stress_levels({"sigma_min_pa": stress_range[0], "sigma_max_pa": stress_range[1], "n_levels": 31})
    curve = single_grain.reference_curve(hertz_law(nu), levels, R, 1e-3)
    fit = fit_power_law(curve["effective_stress_pa"], curve["bulk_modulus_pa"])
    assert abs(fit.exponent - published_exponent("hertz", nu, *stress_range)) < 0.0006
    assert round(fit.r_squared, 4) >= 0.9999  # the paper quotes R^2 > 0.9999, i.e. to four decimals
