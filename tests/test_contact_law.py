"""The composite ContactLaw: registry, parameters, validation, dispatch, and the linear law."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.contact import hertz, lateral_extension, linear, rough_gt, rough_power, tatara
from analysis.contact.law import (BASE_LAWS, PARAMETER_FIELDS, ROUGHNESS_LAWS, ContactLaw, law_fields,
                                  law_parameter_names, expanded_force_and_stiffness, make_law,
                                  pair_overlap_at_stress, validate_law)
from analysis.schema import CaseError, validate_section
from analysis import single_grain

E = 69.6e9
NU = 0.2
R = 1.0e-3


def _config(**law):
    return {"law": validate_section("law", law, law_fields()), "packing": {"radius_m": R}}


def test_registry_and_every_field_documented():
    assert set(BASE_LAWS) == {"hertz", "tatara", "linear"}
    assert set(ROUGHNESS_LAWS) == {"rough_gt", "rough_power"}
    fields = law_fields()
    for key, spec in fields.items():
        assert spec.description and spec.unit and spec.default is not None, key
    for base in BASE_LAWS:
        for roughness in ("none", *ROUGHNESS_LAWS):
            assert law_parameter_names(base, roughness) <= set(fields)
    assert law_parameter_names("hertz", "none") == set()
    assert law_parameter_names("linear", "none") == {"linear_calibration_overlap_m"}
    assert law_parameter_names("tatara", "rough_gt") == {"rms_roughness_m", "asperity_radius_m",
                                                         "asperity_density_product"}
    assert law_parameter_names("hertz", "rough_power") == {"rms_roughness_m", "roughness_exponent",
                                                           "transition_alpha"}


def test_default_is_stock_hertz():
    config = _config()
    validate_law(config)
    law = make_law(config["law"], E, NU)
    assert law.is_stock_hertz and law.label == "hertz" and law.parameters == {}
    overlaps = np.logspace(-9, -5, 7)
    assert_allclose(law.normal_force(overlaps, R), hertz.normal_force(overlaps, R, E, NU), rtol=1e-15)


def test_make_law_passes_only_the_needed_parameters_and_dispatches():
    config = _config(base="tatara", roughness="rough_power", lateral_extension=True, rms_roughness_m=0.5e-6)
    validate_law(config)
    law = make_law(config["law"], E, NU)
    # a non-default rms roughness is part of the label, so a roughness sweep keeps its rows apart
    assert law.label == "tatara+rough_power@0.5um+lateral_extension" and not law.is_stock_hertz
    assert make_law({**config["law"], "rms_roughness_m": 0.25e-6}, E, NU).label == "tatara+rough_power+lateral_extension"
    assert law.parameters == {"rms_roughness_m": 0.5e-6, "roughness_exponent": 2.0, "transition_alpha": 0.05}
    overlaps = np.array([1e-7, 1e-6, 1e-5])
    expected = rough_power.normal_force(overlaps, R, E, NU, R, base="tatara", rms_roughness_m=0.5e-6)
    assert_allclose(law.normal_force(overlaps, R, R), expected, rtol=1e-15)
    assert_allclose(law.overlap_from_force(law.normal_force(overlaps, R), R), overlaps, rtol=1e-12)
    assert hash(law) == hash(make_law(config["law"], E, NU)) and law == make_law(config["law"], E, NU)
    assert {law: 1}[make_law(config["law"], E, NU)] == 1
    linear_law = make_law(_config(base="linear")["law"], E, NU)
    assert_allclose(linear_law.normal_stiffness(overlaps, R), linear.spring_constant(R, E, NU), rtol=1e-15)
    gt = make_law(_config(roughness="rough_gt")["law"], E, NU)
    assert_allclose(gt.normal_force(overlaps, R), rough_gt.normal_force(overlaps, R, E, NU), rtol=1e-15)
    assert gt.roughness_parameter(34.1768, R) == pytest.approx(0.05, rel=1e-5)
    assert law_fields()["roughness"].default == "none" and law_fields()["base"].default == "hertz"


@pytest.mark.parametrize("law, field", [
    ({"base": "linear", "roughness": "rough_gt"}, "law.roughness"),
    ({"base": "linear", "lateral_extension": True}, "law.lateral_extension"),
    ({"roughness": "rough_power", "rms_roughness_m": 20e-6}, "law.rms_roughness_m"),
    ({"roughness": "rough_gt", "asperity_radius_m": 0.1e-6}, "law.asperity_radius_m"),
])
def test_bad_combinations_name_the_field(law, field):
    with pytest.raises(CaseError) as error:
        validate_law(_config(**law))
    assert error.value.field == field


@pytest.mark.parametrize("key, value", [("rms_roughness_m", -1e-7), ("roughness_exponent", 1.2),
                                        ("transition_alpha", 0.0), ("linear_calibration_overlap_m", 0.0),
                                        ("asperity_density_product", float("nan"))])
def test_bad_parameter_values_name_the_field(key, value):
    with pytest.raises(CaseError) as error:
        validate_section("law", {key: value}, law_fields())
    assert error.value.field == f"law.{key}"
    assert key in PARAMETER_FIELDS


def test_linear_law_matches_hertz_at_the_calibration_overlap():
    for partner in (np.inf, R, 0.5 * R):
        calibration = 2e-6
        f = linear.normal_force(calibration, R, E, NU, partner, linear_calibration_overlap_m=calibration)
        assert_allclose(f, hertz.normal_force(calibration, R, E, NU, partner), rtol=1e-14)
    overlaps = np.logspace(-9, -5, 9)
    force = linear.normal_force(overlaps, R, E, NU)
    assert_allclose(np.polyfit(np.log(overlaps), np.log(force), 1)[0], 1.0, rtol=1e-12)
    assert_allclose(linear.overlap_from_force(force, R, E, NU), overlaps, rtol=1e-14)
    assert_allclose(linear.normal_force([-1e-6, 0.0], R, E, NU), 0.0)


def test_single_grain_with_tatara_and_lateral_extension():
    # one grain in six walls: delta = delta_Tatara(F) - 2 U(F)
    law = ContactLaw("tatara", E, NU, lateral_extension=True)
    force = 50.0
    expected = tatara.overlap_from_force(force, R, E, NU) - 2.0 * lateral_extension.radial_expansion(force, R, E, NU)
    assert_allclose(single_grain.wall_approach(law, force, R), expected, rtol=1e-14)
    state = single_grain.grain_state(law, 1e6, R)
    assert_allclose(state.effective_stress_pa, 1e6, rtol=1e-12)
    # exact tangent modulus against the probe secant
    assert_allclose(single_grain.probe_bulk_modulus(law, 1e6, R, 1e-4),
                    single_grain.tangent_bulk_modulus(law, 1e6, R), rtol=1e-6)


def test_gt_parameter_out_of_tested_range_names_the_field():
    with pytest.raises(CaseError) as error:
        validate_law(_config(roughness="rough_gt", asperity_density_product=1e-6))
    assert error.value.field == "law.asperity_density_product"
    validate_law(_config(roughness="rough_gt", rms_roughness_m=1e-6))      # the sweep's end is fine


@pytest.mark.parametrize("table", [{"base": "hertz"}, {"base": "tatara"},
                                   {"base": "hertz", "roughness": "rough_power"},
                                   {"base": "tatara", "roughness": "rough_power"},
                                   {"base": "hertz", "roughness": "rough_gt"}])
def test_force_and_stiffness_in_one_evaluation_equal_the_separate_kernels(table):
    """ContactLaw.normal_force_and_stiffness (one Tatara root solve) gives exactly what normal_force and
    normal_stiffness give, on both sides of the rough transition, for grain-grain and grain-wall pairs; and
    its tangent is the derivative of its force."""
    law = make_law(table, 69.6e9, 0.2)
    radius = np.full(6, 1e-3)
    partner = np.array([np.inf, 1e-3, 0.8e-3, np.inf, 1.2e-3, 1e-3])
    overlap = np.array([1e-8, 3e-7, 2e-6, 1e-5, 4e-5, 1e-4])
    force, stiffness = law.normal_force_and_stiffness(overlap, radius, partner)
    assert_allclose(force, law.normal_force(overlap, radius, partner), rtol=1e-13)
    assert_allclose(stiffness, law.normal_stiffness(overlap, radius, partner), rtol=1e-13)
    step = 1e-6 * overlap
    numeric = (law.normal_force(overlap + step, radius, partner) - law.normal_force(overlap - step, radius, partner)) / (2 * step)
    assert_allclose(stiffness, numeric, rtol=1e-5)


def test_pair_overlap_at_stress_is_the_pair_law_at_the_grain_cross_section_force():
    """delta at F = sigma' (2R)^2 between two equal grains: Hertz's closed form with R* = R/2."""
    law = make_law({"base": "hertz"}, 69.6e9, 0.2)
    radius, stress = 1e-3, 1e6
    force = stress * (2 * radius) ** 2
    effective_modulus = 69.6e9 / (2 * (1 - 0.2 ** 2))
    closed = (3 * force / (4 * effective_modulus * np.sqrt(radius / 2))) ** (2 / 3)
    assert pair_overlap_at_stress(law, stress, radius) == pytest.approx(closed, rel=1e-12)


def test_normal_curvature_is_hertz_closed_form():
    """Hertz F = K delta^1.5 between two grains: F'' = 0.75 K delta^-0.5 = k / (2 delta), to the central
    difference's truncation (1e-4 relative step: ~1e-8)."""
    law = make_law({"base": "hertz", "lateral_extension": False, "roughness": "none"}, E, NU)
    overlap = np.array([1e-7, 1e-6, 1e-5])
    slope = law.normal_stiffness(overlap, R, R)
    assert_allclose(law.normal_curvature(overlap, R, R), slope / (2.0 * overlap), rtol=1e-7)


def test_second_order_expansion_error_is_third_order():
    """expanded_force_and_stiffness about delta_0 against Tatara's exact force: halving the step d cuts the force
    error 8-fold (third order) and the slope error 4-fold; at d = 0 it is the law itself."""
    law = make_law({"base": "tatara", "lateral_extension": False, "roughness": "none"}, E, NU)
    start = np.array([2e-6])
    force, slope, curvature = (law.normal_force(start, R, R), law.normal_stiffness(start, R, R),
                               law.normal_curvature(start, R, R))
    errors = []
    for step in (2e-7, 1e-7):
        expanded, tangent = expanded_force_and_stiffness(force, slope, curvature, step)
        errors.append((abs(expanded - law.normal_force(start + step, R, R))[0],
                       abs(tangent - law.normal_stiffness(start + step, R, R))[0]))
    assert 7.0 < errors[0][0] / errors[1][0] < 9.0 and 3.5 < errors[0][1] / errors[1][1] < 4.5
    assert_allclose(expanded_force_and_stiffness(force, slope, curvature, 0.0)[0], force, rtol=1e-15)


def test_expansion_is_exact_for_hertz_from_a_contact_just_closed():
    # the hook expands about the update's overlap; under the phased onset a contact just closed inside a bulge has
    # delta_0 = 2 u_0 -> 0, where F's curvature diverges: g = F^(2/3) is linear in delta for Hertz, so the expansion
    # must stay exact from delta_0 = 1e-12 m to 100 times that (a Taylor series of F is 3.8 times too large there)
    law = make_law({"base": "hertz", "lateral_extension": False, "roughness": "none"}, E, NU)
    start = np.array([1e-12])
    force, slope, curvature = (law.normal_force(start, R, R), law.normal_stiffness(start, R, R),
                               law.normal_curvature(start, R, R))
    for factor in (0.5, 3.0, 100.0):
        expanded, tangent = expanded_force_and_stiffness(force, slope, curvature, (factor - 1.0) * start)
        assert_allclose(expanded, law.normal_force(factor * start, R, R), rtol=1e-6)
        assert_allclose(tangent, law.normal_stiffness(factor * start, R, R), rtol=1e-6)
    taylor = force + 99 * start * (slope + 0.5 * curvature * 99 * start)
    assert taylor[0] > 3 * law.normal_force(100 * start, R, R)[0]
