"""The laws inside the analytic single grain (six rigid walls): stress exponents of K0 = A sigma'^n.

Measured with the defaults (R = 1 mm, G = 29 GPa, nu = 0.2), 9 log-spaced levels, exact tangent K0:

| law                               | 10 kPa-1 MPa | 100 kPa-100 MPa | 50-200 MPa |
|-----------------------------------|--------------|-----------------|------------|
| hertz                             | 0.334        | 0.338           | 0.361      |
| hertz+rough_power                 | 0.500        | 0.453           | 0.361      |
| hertz+rough_gt                    | 0.573        | 0.400           | 0.370      |
| tatara+rough_gt+lateral_extension | 0.578        | 0.417           | 0.411      |
"""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis import single_grain
from analysis.contact.law import make_law
from analysis.fitting import fit_power_law

E = 69.6e9
NU = 0.2
R = 1.0e-3
RANGES = [(1e4, 1e6), (1e5, 1e8), (5e7, 2e8)]


def _exponent(law, low, high):
    stresses = np.logspace(np.log10(low), np.log10(high), 9)
    moduli = [single_grain.tangent_bulk_modulus(law, s, R) for s in stresses]
    return fit_power_law(stresses, moduli).exponent


@pytest.mark.parametrize("table, expected", [
    ({}, [0.3337, 0.3384, 0.3612]),
    ({"roughness": "rough_power"}, [0.5004, 0.4533, 0.3612]),
    ({"roughness": "rough_gt"}, [0.5733, 0.4003, 0.3697]),
    ({"base": "tatara", "roughness": "rough_gt", "lateral_extension": True}, [0.5780, 0.4167, 0.4112]),
])
def test_single_grain_exponents(table, expected):
    law = make_law(table, E, NU)
    assert_allclose([_exponent(law, *r) for r in RANGES], expected, atol=1e-3)


def test_power_law_gives_one_half_well_below_the_joint():
    # joint at F_T = 34 N, i.e. ~8.5 MPa: far below it k ~ F^(1/2), so n -> 1/2 (box shrinkage ~1e-5)
    law = make_law({"roughness": "rough_power"}, E, NU)
    assert_allclose(_exponent(law, 1e3, 1e5), 0.5, atol=2e-4)
