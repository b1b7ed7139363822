"""Report aggregation of packing exponents: paired law differences over seeds, and the spread of n."""
import numpy as np
import pandas

from analysis.packing_report import POISSON_LAW, poisson_and_roughness_effects, seed_spread


def synthetic_exponents(seed_noise: np.ndarray, pair_noise: np.ndarray, effect: float) -> pandas.DataFrame:
    rows = []
    for seed, (noise, pair) in enumerate(zip(seed_noise, pair_noise), start=1):
        for law, n in (("hertz", 0.35 + noise), (POISSON_LAW, 0.35 + noise + effect + pair)):
            rows.append({"packing": "random_mono_N300", "family": "random_mono", "seed": seed, "law": law, "nu": 0.2,
                         "range": "0.1–100 MPa", "range_index": 0, "n": n, "n_stderr": 0.005, "n_grains": 300,
                         "grain_n": 0.36 if law != "hertz" else 0.34, "grain_n_hertz": 0.34})
    return pandas.DataFrame(rows)


def test_law_difference_is_paired_by_seed_and_its_standard_error_recovered():
    rng = np.random.default_rng(3)
    seed_noise = rng.normal(0.0, 0.02, 6)  # sample-to-sample scatter, common to both laws of a seed
    pair_noise = rng.normal(0.0, 0.002, 6)  # what does not cancel between the laws
    exponents = synthetic_exponents(seed_noise, pair_noise, effect=0.015)
    effects = poisson_and_roughness_effects(exponents)
    row = dict(zip(effects.columns, effects.iloc[0]))
    assert row["seeds"] == 6
    np.testing.assert_allclose(row[f"Δn {POISSON_LAW}"], 0.015 + pair_noise.mean(), atol=1e-12)
    np.testing.assert_allclose(row[f"± Δn {POISSON_LAW}"], pair_noise.std(ddof=1) / np.sqrt(6), rtol=1e-12)
    np.testing.assert_allclose(row[f"grain Δn {POISSON_LAW}"], 0.02, atol=1e-12)
    # the pairing removes the sample scatter: the error of the difference is far below the spread of n
    spread = seed_spread(exponents)
    hertz = spread[spread.law == "hertz"].iloc[0]
    np.testing.assert_allclose(hertz["std n"], seed_noise.std(ddof=1), rtol=1e-12)
    assert row[f"± Δn {POISSON_LAW}"] < 0.2 * hertz["std n"]
    assert hertz["seeds"] == 6 and hertz["N"] == 300


def test_duplicate_runs_of_one_seed_count_once_and_a_single_seed_has_no_error():
    exponents = synthetic_exponents(np.array([0.0]), np.array([0.0]), effect=0.01)
    doubled = pandas.concat([exponents, exponents], ignore_index=True)
    effects = poisson_and_roughness_effects(doubled)
    row = dict(zip(effects.columns, effects.iloc[0]))
    assert row["seeds"] == 1 and np.isnan(row[f"± Δn {POISSON_LAW}"])
    np.testing.assert_allclose(row[f"Δn {POISSON_LAW}"], 0.01, atol=1e-12)
    assert seed_spread(doubled).empty
