"""The probe-uncertainty bound against a measured cancellation, and the validity warning."""
import numpy as np

from analysis import single_grain
from analysis.contact.law import make_law
from analysis.probes import (DOUBLE_ROUNDING, force_rounding, machine_epsilon, modulus_relative_uncertainty,
                             strain_warning)


def test_machine_epsilon_of_double():
    assert machine_epsilon(53) == np.finfo(float).eps


def test_bound_covers_the_actual_cancellation_error_in_double():
    # Probe K0 at 200 MPa computed in double with ever smaller Delta: the error against the exact
    # tangent must stay below the bound, and the bound must grow as 1/Delta.
    law = make_law({}, 69.6e9, 0.2)
    exact = single_grain.tangent_bulk_modulus(law, 2e8, 1e-3)
    bounds = []
    for delta in (1e-4, 1e-7, 1e-10, 1e-12):
        low = single_grain.grain_state(law, 2e8 * (1 - delta), 1e-3)
        high = single_grain.grain_state(law, 2e8 * (1 + delta), 1e-3)
        strain = np.log(low.box_volume_m3 / high.box_volume_m3)
        modulus = (high.effective_stress_pa - low.effective_stress_pa) / strain
        bound = modulus_relative_uncertainty(low.effective_stress_pa, high.effective_stress_pa, strain,
                                             machine_epsilon(53))
        truncation = delta ** 2  # the secant's own O(Delta^2) bias
        assert abs(modulus / exact - 1) <= bound + 10 * truncation
        bounds.append(bound)
    assert bounds[-1] > 1e-4  # Delta = 1e-12 in double is flagged
    slope = np.polyfit(np.log10([1e-4, 1e-7, 1e-10, 1e-12]), np.log10(bounds), 1)[0]
    assert abs(slope + 1) < 0.05


def test_law_residual_enters_as_residual_over_delta():
    base = modulus_relative_uncertainty(0.999, 1.001, 1e-3, 0.0, law_residual=1e-9)
    assert abs(base - (1e-9 - DOUBLE_ROUNDING) / 1e-3) < 1e-12
    # a residual at double's own rounding level says nothing about the law
    assert modulus_relative_uncertainty(0.999, 1.001, 1e-3, 0.0, law_residual=2e-16) == 0.0


def test_force_rounding_grows_as_overlap_shrinks():
    assert force_rounding(1e-16, 2e-3, 2e-5) == 1e-16 * (1 + 150)
    assert force_rounding(1e-16, 2e-3, 0.0) == float("inf")


def test_strain_warning():
    assert strain_warning(40e-6, 1e-3, "hertz") is None
    assert "exceeds" in strain_warning(60e-6, 1e-3, "hertz")
