"""The report's first screen (analysis.report_summary): every number is computed from the tables given to it."""
import numpy as np
import pandas
import pytest

from analysis import report_summary


def grain_rows(values: dict) -> pandas.DataFrame:
    return pandas.DataFrame([{"family": "single_grain", "law": law, "nu": nu, "sigma_min_Pa": low, "sigma_max_Pa": high,
                              "n": n} for (law, nu, low, high), n in values.items()])


def test_single_grain_line_gives_the_poisson_and_roughness_differences():
    rows = grain_rows({("hertz", 0.49, 1e5, 1e8): 0.3369, ("tatara+lateral_extension", 0.49, 1e5, 1e8): 0.3638,
                       ("hertz", 0.49, 5e7, 2e8): 0.3542, ("tatara+lateral_extension", 0.49, 5e7, 2e8): 0.3961,
                       ("hertz", 0.2, 1e5, 1e8): 0.3381, ("hertz+rough_power", 0.2, 1e5, 1e8): 0.4554})
    line = report_summary.single_grain_line(rows)
    assert "+0.0269 over 0.1–100 MPa" in line and "+0.0419 over 50–200 MPa" in line
    assert "the paper's FEM − Hertz: +0.0283" in line and "+0.0900" in line  # 0.3650 - 0.3367, 0.4446 - 0.3546
    assert "hertz+rough_power +0.1173" in line and "rough_gt" not in line


def test_assembly_line_takes_the_largest_packing_per_boundary():
    effects = pandas.DataFrame([
        {"packing": "random_mono_N300", "family": "random_mono", "nu": 0.2, "range": "0.1–100 MPa", "seeds": 4,
         "Δn tatara+lateral_extension": 0.010, "± Δn tatara+lateral_extension": 0.003},
        {"packing": "random_mono_N1000", "family": "random_mono", "nu": 0.2, "range": "0.1–100 MPa", "seeds": 3,
         "Δn tatara+lateral_extension": 0.008, "± Δn tatara+lateral_extension": 0.002},
        {"packing": "random_mono_N1000_periodic", "family": "random_mono_periodic", "nu": 0.2, "range": "0.1–100 MPa",
         "seeds": 1, "Δn tatara+lateral_extension": 0.013, "± Δn tatara+lateral_extension": np.nan}])
    line = report_summary.assembly_line(effects)
    assert "+0.0080 ± 0.0020 (random_mono_N1000, ν = 0.2, 3 seeds, walls)" in line
    assert "+0.0130 (random_mono_N1000_periodic, ν = 0.2, 1 seed, periodic cell)" in line
    assert "N300" not in line
    assert "no random packing" in report_summary.assembly_line(pandas.DataFrame())


def test_fem_line_compares_with_the_published_exponents():
    fem = pandas.DataFrame([{"poisson_ratio": 0.49, "sigma_min_pa": 5e7, "sigma_max_pa": 2e8, "exponent_curve": 0.4273}])
    line = report_summary.fem_line(fem)
    assert "ν = 0.49, 50–200 MPa: 0.4273 against 0.4446 (-0.0173)" in line
    assert "not generated" in report_summary.fem_line(pandas.DataFrame())


def test_assembly_line_counts_the_law_s_own_pairs():
    """A law run on two of the three Hertz seeds is 'two seeds', not three."""
    effects = pandas.DataFrame([{"packing": "random_mono_N1000", "family": "random_mono", "nu": 0.2,
                                 "range": "0.1–100 MPa", "seeds": 3, "Δn tatara+lateral_extension": 0.005,
                                 "± Δn tatara+lateral_extension": 0.006, "pairs tatara+lateral_extension": 2}])
    assert "(random_mono_N1000, ν = 0.2, 2 seeds, walls)" in report_summary.assembly_line(effects)


def test_assembly_line_gives_every_nu_of_the_largest_packing():
    rows = [{"packing": "random_mono_N300", "family": "random_mono", "nu": nu, "range": "0.1–100 MPa", "seeds": 1,
             "Δn tatara+lateral_extension": dn} for nu, dn in ((0.01, 0.004), (0.2, 0.011), (0.49, 0.0125))]
    line = report_summary.assembly_line(pandas.DataFrame(rows))
    assert line.index("ν = 0.01") < line.index("ν = 0.2") < line.index("ν = 0.49") and "+0.0125" in line


def test_assembly_line_gives_both_ranges_each_nu_at_its_largest_packing_beside_one_grain():
    """The Poisson-effect study: nu = 0.2 ran at N = 300 only, nu = 0.49 at N = 300 and 1000; both ranges."""
    rows = [{"packing": packing, "family": "random_mono", "nu": nu, "range": range_label, "seeds": seeds,
             "Δn tatara+lateral_extension": dn, "± Δn tatara+lateral_extension": 0.004,
             "grain Δn tatara+lateral_extension": grain}
            for range_label, grain_scale in (("0.1–100 MPa", 1.0), ("50–200 MPa", 2.0))
            for packing, nu, seeds, dn, grain in (("random_mono_N300", 0.2, 24, 0.019, 0.0162),
                                                  ("random_mono_N300", 0.49, 24, 0.027, 0.0275),
                                                  ("random_mono_N1000", 0.49, 5, 0.021 * grain_scale, 0.0275))]
    line = report_summary.assembly_line(pandas.DataFrame(rows))
    low, high = line.index("0.1–100 MPa:"), line.index("50–200 MPa:")
    assert low < high
    assert "+0.0190 ± 0.0040 (random_mono_N300, ν = 0.2, 24 seeds, walls) against one grain's +0.0162" in line[:high]
    assert "+0.0210 ± 0.0040 (random_mono_N1000, ν = 0.49, 5 seeds, walls)" in line[:high]
    assert "+0.0420 ± 0.0040 (random_mono_N1000, ν = 0.49, 5 seeds, walls)" in line[high:]
    assert "+0.0270" not in line  # nu = 0.49 at N = 300 is in the tables below, not on the first screen
