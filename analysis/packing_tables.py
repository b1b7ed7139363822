"""Tables of assembly runs (lattices and random packings), computed from the level tables and sidecars only.

``results`` is what :func:`analysis.run_tables.load_results` returns: (level table, sidecar) per run. These
are the numbers the packing sections of the report (:mod:`analysis.packing_report`) print and discuss:
exponents with the single grain's on the same levels, law differences paired by seed, the spread of n
between seeds, fabric, and the size series (G0 and m: analysis.g0_study).
"""
from __future__ import annotations

import numpy as np
import pandas

from analysis import run_tables, single_grain
from analysis.contact.hertz import young_modulus
from analysis.contact.law import make_law
from analysis.fitting import fit_power_law

POISSON_LAW = "tatara+lateral_extension"
DELTA_LAWS = (POISSON_LAW, "hertz+rough_power", "tatara+rough_power+lateral_extension")  # against Hertz
REARRANGEMENT_RATIO = 0.3  # K_DEM / K_EMT below this: the packing rearranged during the probe
HERTZ_LAW_TABLE = {"base": "hertz", "lateral_extension": False, "roughness": "none"}


def grain_exponent(sidecar: dict, levels: pandas.DataFrame, hertz: bool = False) -> float:
    """n of the analytic single grain (analysis.single_grain) with the run's law (or Hertz), nu, probe, R, on
    the run's own stress levels: the single-grain reference of a packing row on the same grid.

    NaN where that reference cannot be computed: a law table make_law rejects (CaseError, a ValueError),
    a root of sigma'(F) that is not bracketed or does not converge (brentq: ValueError, RuntimeError), or a
    curve that is no positive power law (fit_power_law: ValueError).
    """
    case = sidecar["case"]
    nu = case["material"]["poisson_ratio"]
    young = float(young_modulus(case["material"]["shear_modulus_pa"], nu))
    try:
        law = make_law(HERTZ_LAW_TABLE if hertz else case["law"], young, nu)
        curve = single_grain.reference_curve(law, levels.sigma_target_pa.to_numpy(), case["packing"]["radius_m"],
                                             case["loading"]["probe_relative_size"])
        return fit_power_law(curve["effective_stress_pa"], curve["bulk_modulus_pa"]).exponent
    except (ValueError, RuntimeError):
        return float("nan")


def replica_of(sidecar: dict) -> int:
    """``packing.replica`` of a run (0 for runs recorded before the field existed and for non-packings)."""
    return int(sidecar.get("case", {}).get("packing", {}).get("replica", 0))


def exponent_table(results) -> pandas.DataFrame:
    """n per run and stress range, with the single grain's n on the same levels (law and Hertz) and K/K_EMT."""
    rows = []
    for table, sidecar in results:
        ranges = sidecar["case"]["loading"]["ranges"]
        for range_index, levels in table.groupby("range_index"):
            levels = run_tables.measured_levels(levels)
            if len(levels) < 3:
                continue
            stress_range = ranges[int(range_index)]
            rearranged = 0
            if "emt_bulk_modulus_pa" in levels:
                # a frictionless packing near jamming can rearrange between its probes (an irreversible jump of
                # the volume): its secant K then falls far below EMT. Such levels are not elastic moduli: left
                # out of n.
                jumped = (levels.bulk_modulus_pa / levels.emt_bulk_modulus_pa < REARRANGEMENT_RATIO).to_numpy()
                rearranged = int(jumped.sum())
                if rearranged and len(levels) - rearranged >= 3:
                    levels = levels[~jumped]
            fit = fit_power_law(levels.effective_stress_pa, levels.bulk_modulus_pa)
            row = {"packing": levels.packing.iloc[0], "family": run_tables.packing_family(sidecar),
                   "rearranged_levels": rearranged, "grain_n": grain_exponent(sidecar, levels),
                   "grain_n_hertz": grain_exponent(sidecar, levels, hertz=True),
                   "law": levels.law.iloc[0], "nu": float(levels.poisson_ratio.iloc[0]),
                   "range": f"{stress_range['sigma_min_pa'] / 1e6:g}–{stress_range['sigma_max_pa'] / 1e6:g} MPa",
                   "range_index": int(range_index), "n": fit.exponent, "n_stderr": fit.exponent_stderr,
                   "n_grains": int(sidecar.get("n_grains", 1)),
                   "seed": int(sidecar["case"].get("packing", {}).get("seed", 1)),
                   "replica": replica_of(sidecar)}
            if "emt_bulk_modulus_pa" in levels:
                ratio = levels.bulk_modulus_pa / levels.emt_bulk_modulus_pa
                row.update({"K/K_EMT_low": float(ratio.iloc[0]), "K/K_EMT_high": float(ratio.iloc[-1])})
            rows.append(row)
    return pandas.DataFrame(rows)


def poisson_and_roughness_effects(exponents: pandas.DataFrame) -> pandas.DataFrame:
    """Per packing, nu and range: Delta n = n(law) - n(hertz) for the Poisson-corrected and the rough laws.

    Differences are taken seed by seed (with the Hertz preparation, both laws of one seed start from the
    same packing, so the difference is paired) and then averaged over the seeds; ``seeds`` says how many Hertz
    seeds there are, ``pairs <law>`` how many of them the law has, and ``± Δn <law>`` is the standard error of that
    mean (NaN for one pair). ``family`` is the packing family
    (:func:`analysis.run_tables.packing_family`), for grouping; the report does not print it.
    """
    if exponents.empty:
        return pandas.DataFrame()
    exponents = exponents.drop_duplicates(["packing", "seed", "law", "nu", "range"])
    per_seed = []
    for (packing, seed, nu, range_label), group in exponents.groupby(["packing", "seed", "nu", "range"]):
        by_law = dict(zip(group.law, group.n))
        if "hertz" not in by_law:
            continue
        grain = dict(zip(group.law, group.grain_n - group.grain_n_hertz))
        for law, n in by_law.items():
            if law in DELTA_LAWS:
                per_seed.append({"packing": packing, "family": group.family.iloc[0], "seed": seed, "nu": nu,
                                 "range": range_label, "law": law,
                                 "n_hertz": by_law["hertz"], "dn": n - by_law["hertz"],
                                 "grain_dn": grain.get(law, float("nan"))})
    if not per_seed:
        return pandas.DataFrame()
    frame = pandas.DataFrame(per_seed)
    rows = []
    for (packing, nu, range_label), group in frame.groupby(["packing", "nu", "range"]):
        hertz = group.drop_duplicates("seed").n_hertz
        family = group.family.iloc[0]
        row = {"packing": packing, "family": family, "nu": nu, "range": range_label, "seeds": int(hertz.size),
               "n_hertz": float(hertz.mean())}
        for law, of_law in group.dropna(subset=["law"]).groupby("law"):
            row[f"Δn {law}"] = float(of_law.dn.mean())
            row[f"pairs {law}"] = int(len(of_law))  # the seeds of this law with a Hertz partner ('seeds': Hertz's)
            row[f"± Δn {law}"] = float(of_law.dn.std(ddof=1) / np.sqrt(len(of_law))) if len(of_law) > 1 \
                else float("nan")
            if family != "single_grain":
                row[f"grain Δn {law}"] = float(of_law.grain_dn.mean())
        rows.append(row)
    result = pandas.DataFrame(rows)
    return result.sort_values(["range", "nu", "packing"]).reset_index(drop=True)


def seed_spread(exponents: pandas.DataFrame) -> pandas.DataFrame:
    """Sample-to-sample spread of n: for every packing label, law, nu and range run with two seeds or more,
    the mean, standard deviation and range of n over the seeds, beside the mean fit error of one run."""
    rows = []
    if exponents.empty:
        return pandas.DataFrame()
    exponents = exponents.drop_duplicates(["packing", "seed", "law", "nu", "range"])
    for (packing, law, nu, range_label), group in exponents.groupby(["packing", "law", "nu", "range"]):
        if group.seed.nunique() < 2:
            continue
        rows.append({"packing": packing, "N": int(group.n_grains.iloc[0]), "law": law, "nu": nu,
                     "range": range_label, "seeds": int(group.seed.nunique()), "mean n": float(group.n.mean()),
                     "std n": float(group.n.std(ddof=1)), "min n": float(group.n.min()), "max n": float(group.n.max()),
                     "fit stderr (mean)": float(group.n_stderr.mean())})
    frame = pandas.DataFrame(rows)
    return frame.sort_values(["law", "range", "N"]).reset_index(drop=True) if not frame.empty else frame


def fabric_table(results) -> pandas.DataFrame:
    """Fabric of every assembly run at its lowest and highest level (one law and nu per packing)."""
    rows = []
    for table, sidecar in results:
        if "coordination_number" not in table:
            continue
        for label, level in (("lowest", table.loc[table.effective_stress_pa.idxmin()]),
                             ("highest", table.loc[table.effective_stress_pa.idxmax()])):
            rows.append({"packing": level.packing, "law": level.law, "nu": level.poisson_ratio,
                         "level": label, "σ′ [MPa]": level.effective_stress_pa / 1e6, "porosity": level.porosity,
                         "Z": level.coordination_number, "rattlers": level.rattler_fraction,
                         "wall contacts": level.wall_contact_fraction, "f_max/<f>": level.max_contact_force_ratio,
                         "cov(f)": level.contact_force_cov, "LW/σ_wall − 1": level.love_weber_rel_diff,
                         "K/K_EMT": level.bulk_modulus_pa / level.emt_bulk_modulus_pa})
    frame = pandas.DataFrame(rows)
    if frame.empty:
        return frame
    # one row pair per packing (its first law/nu) keeps the table short; every run's fabric is in its table
    first = frame.drop_duplicates(["packing", "level"])
    return first.reset_index(drop=True)


SIZE_SERIES_STRESS_PA = (1.0e5, 1.0e7)  # the levels every size-series source has (0.1-10 MPa)


def size_series(results) -> pandas.DataFrame:
    """K0 and n against N for random mono Hertz packings at nu = 0.2, fitted on the same levels for every N.

    Sources: cases/large/packing_size_series.toml (seed 11, 0.1-10 MPa) and the seed-spread Hertz runs (seeds
    1-4, 0.1-100 MPa, whose first five levels are the same 0.1-10 MPa grid); a (N, seed) pair present in both
    is the same packing and counted once. Per N: the mean over seeds and, with several seeds, the standard
    deviation of n between them."""
    low, high = SIZE_SERIES_STRESS_PA
    samples = {}
    for table, sidecar in results:
        name = sidecar.get("case_name", "")
        if not (name.startswith("packing_size_series") or name == "packing_seed_spread_hertz"):
            continue
        first = table[(table.range_index == 0) & (table.sigma_target_pa >= low * 0.999)
                      & (table.sigma_target_pa <= high * 1.001)]
        if len(first) < 3:
            continue
        fit = fit_power_law(first.effective_stress_pa, first.bulk_modulus_pa)
        at = first.iloc[int(np.argmin(np.abs(np.log(first.effective_stress_pa / 1e6))))]
        key = (int(sidecar.get("n_grains", 0)), int(sidecar["case"]["packing"]["seed"]))
        samples.setdefault(key, {"N": key[0], "n": fit.exponent, "K0 near 1 MPa [MPa]": at.bulk_modulus_pa / 1e6,
                                 "K/K_EMT": at.bulk_modulus_pa / at.emt_bulk_modulus_pa,
                                 "wall contacts": at.wall_contact_fraction, "porosity": at.porosity})
    frame = pandas.DataFrame(list(samples.values()))
    if frame.empty:
        return frame
    grouped = frame.groupby("N")
    table = grouped.mean().reset_index()
    table.insert(1, "seeds", grouped.size().to_numpy())
    table.insert(3, "n seed sd", grouped["n"].std(ddof=1).to_numpy())
    table.insert(0, "stress range", f"{low / 1e6:g}-{high / 1e6:g} MPa")
    return table.sort_values("N").reset_index(drop=True)
