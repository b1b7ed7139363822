"""The exponent fit recovers known truths from synthetic power laws."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.fitting import fit_power_law, local_exponent


@pytest.mark.parametrize("exponent", [1 / 3, 0.5, 0.3650])
def test_exact_power_law(exponent):
    stress = np.logspace(5, 8, 31)
    fit = fit_power_law(stress, 3.2e6 * stress ** exponent)
    assert abs(fit.exponent - exponent) < 1e-12
    assert_allclose(fit.prefactor, 3.2e6, rtol=1e-10)
    assert fit.r_squared > 1 - 1e-12 and fit.exponent_stderr < 1e-7  # stderr ~ sqrt(rounding)
    assert_allclose(local_exponent(stress, 3.2e6 * stress ** exponent), exponent, rtol=1e-10)


def test_noisy_power_law_interval_covers_truth():
    # 200 synthetic data sets with log-normal scatter: the 95 % interval must cover n about 95 % of the time.
    generator = np.random.default_rng(7)
    stress = np.logspace(5, 8, 21)
    covered = 0
    for _ in range(200):
        modulus = 1e7 * stress ** 0.4 * 10 ** generator.normal(0, 0.01, stress.size)
        fit = fit_power_law(stress, modulus)
        covered += fit.exponent_ci95_low <= 0.4 <= fit.exponent_ci95_high
    assert 0.90 <= covered / 200 <= 0.99


def test_rejects_bad_input():
    with pytest.raises(ValueError):
        fit_power_law([1, 2], [1, 2])
    with pytest.raises(ValueError):
        fit_power_law([1, 2, 3], [1, -2, 3])
