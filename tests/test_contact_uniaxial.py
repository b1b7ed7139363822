"""Uniaxial compression of one grain between two walls: the curves behind the paper's Figure 6.3."""
from pathlib import Path

import numpy as np
import pandas as pd
from numpy.testing import assert_allclose

from analysis.contact import hertz
from analysis.contact.law import ContactLaw
from analysis.uniaxial import hertz_tatara_curves, uniaxial_curve

G = 29.0e9
NU = 0.2
E = 2.0 * G * (1.0 + NU)          # 69.6 GPa
R = 1.0e-3
REFERENCE = Path(__file__).parents[1] / "reference" / "constandinou_hanley_2022_tatara_hertz.csv"


def test_published_tatara_hertz_difference_within_rounding():
    published = pd.read_csv(REFERENCE, comment="#")
    curves = hertz_tatara_curves(E, NU, R, published["total_strain"].to_numpy())
    difference = curves["relative_force_difference"]
    assert np.all(np.abs(difference - published["relative_force_difference"]) <= published["rounding"])
    assert_allclose(difference, [0.0521, 0.0904, 0.1167], atol=5e-5)     # what we measure


def test_curve_columns_and_closed_forms():
    strains = np.linspace(0.0, 0.05, 11)
    curve = uniaxial_curve(ContactLaw("hertz", E, NU), R, strains)
    assert_allclose(curve["force_n"], hertz.normal_force(strains * R, R, E, NU), rtol=1e-15)
    # U(R)/R at 5 % strain, Hertz, by hand: F = (4/3) E/(1-nu^2) R^2 0.05^1.5, U/F = 1.2 * 0.177817/(pi E R)
    force = 4.0 / 3.0 * E / (1 - NU ** 2) * R ** 2 * 0.05 ** 1.5
    assert_allclose(curve["radial_strain"][-1], force * 1.2 * 0.1778174593052023 / (np.pi * E * R ** 2), rtol=1e-12)
    assert curve["radial_strain"][-1] == curve["radial_expansion_m"][-1] / R
    assert curve["force_n"][0] == 0.0 and curve["radial_expansion_m"][0] == 0.0
    # lateral extension does not change a uniaxial pair
    with_lateral = uniaxial_curve(ContactLaw("tatara", E, NU, lateral_extension=True), R, strains)
    assert_allclose(with_lateral["force_n"], uniaxial_curve(ContactLaw("tatara", E, NU), R, strains)["force_n"])
    assert np.all(np.diff(with_lateral["stiffness_n_per_m"]) > 0)
