"""The report's first screen: the study's answers in a few lines, each computed from the tables the report is built
from (single-grain exponents, the seed-paired Delta n of assemblies, the G0 study's m, the package FEM against the
published one). Where a table has no rows the line says which runs are missing instead of a number.
"""
from __future__ import annotations

import numpy as np
import pandas

from analysis import g0_study
from analysis.periodic_check import jamming_fits, jamming_sentences, jamming_summary, periodic_check_table
from analysis.packing_tables import POISSON_LAW, exponent_table, poisson_and_roughness_effects
from analysis.reference import package_fem_table, published_exponent
from analysis.wall_effect import wall_effect_samples, wall_effect_sentences, wall_effect_table

ROUGH_LAWS = ("hertz+rough_power", "hertz+rough_gt")
POISSON_NU = 0.49  # the paper's strongest Poisson effect
RANGES_PA = ((1.0e5, 1.0e8), (5.0e7, 2.0e8))  # the paper's two stress ranges


def _range(low: float, high: float) -> str:
    return f"{low / 1e6:g}–{high / 1e6:g} MPa"


def _grain_n(grain: pandas.DataFrame, law: str, nu: float, low: float, high: float) -> float:
    rows = grain[(grain.law == law) & np.isclose(grain.nu, nu) & np.isclose(grain.sigma_min_Pa, low)
                 & np.isclose(grain.sigma_max_Pa, high)]
    return float(rows.n.mean()) if not rows.empty else float("nan")


def single_grain_line(exponents: pandas.DataFrame) -> str:
    """Delta n of the Poisson-corrected law at nu = 0.49 (both ranges) against the paper's FEM - Hertz, and of the
    rough laws at nu = 0.2 over 0.1-100 MPa, for one grain."""
    grain = exponents[exponents.family == "single_grain"] if "family" in exponents else exponents.iloc[0:0]
    if grain.empty:
        return "One grain: no single-grain run in these results (cases/single_grain_*.toml)."
    parts = []
    for low, high in RANGES_PA:
        dn = _grain_n(grain, POISSON_LAW, POISSON_NU, low, high) - _grain_n(grain, "hertz", POISSON_NU, low, high)
        fem, hertz = (published_exponent(method, POISSON_NU, low, high) for method in ("fem", "hertz"))
        if np.isfinite(dn):
            published = f" (the paper's FEM − Hertz: {fem - hertz:+.4f})" if fem is not None and hertz else ""
            parts.append(f"{dn:+.4f} over {_range(low, high)}{published}")
    rough = []
    for law in ROUGH_LAWS:
        dn = _grain_n(grain, law, 0.2, *RANGES_PA[0]) - _grain_n(grain, "hertz", 0.2, *RANGES_PA[0])
        if np.isfinite(dn):
            rough.append(f"{law} {dn:+.4f}")
    text = "One grain: the Poisson effect (Tatara + lateral extension − Hertz, ν = 0.49) changes n by "
    text += "; ".join(parts) if parts else "n/a (no single-grain runs of both laws at ν = 0.49)"
    text += "; roughness (ν = 0.2, 0.1–100 MPa) by " + ("; ".join(rough) if rough else
                                                        "n/a (no rough single-grain runs at ν = 0.2)") + "."
    return text


def _largest_per_nu(group: pandas.DataFrame) -> pandas.DataFrame:
    """The rows to quote of one law and boundary: the monodisperse packings where there are any (the study's
    reference family), else every family; then at each nu the packing with the most grains that ran at it (the most
    seeds where labels tie), in order of nu."""
    mono = group[group.family.isin(("random_mono", "random_mono_periodic"))]
    group = mono if not mono.empty else group
    rows = group.sort_values(["grains", "seeds"]).drop_duplicates("nu", keep="last")
    return rows.sort_values("nu")


def _effect_text(row: pandas.Series, law: str, boundary: str) -> str:
    column = f"Δn {law}"
    error = row.get(f"± {column}", float("nan"))
    pairs = int(row.get(f"pairs {law}", row.seeds))
    text = (f"{law} {row[column]:+.4f}" + (f" ± {error:.4f}" if np.isfinite(error) else "")
            + f" ({row.packing}, ν = {row.nu:g}, {pairs} seed{'s' if pairs > 1 else ''}, {boundary})")
    grain = row.get(f"grain {column}", float("nan"))
    return text + (f" against one grain's {grain:+.4f}" if np.isfinite(grain) else "")


def assembly_line(effects: pandas.DataFrame) -> str:
    """Per stress range, law and boundary, the seed-paired Delta n of the random packings at every nu they ran (at
    each nu the packing with the most grains), beside one grain's Delta n on the same levels where known."""
    if effects.empty:
        return "Assemblies: no random packing has both Hertz and another law in these results."
    frame = effects[effects.family.str.startswith("random")].copy()
    frame["grains"] = frame.packing.str.extract(r"_N(\d+)", expand=False).astype(float)
    frame["boundary"] = np.where(frame.packing.str.endswith("_periodic"), "periodic cell", "walls")
    ranges = []
    for low, high in RANGES_PA:
        of_range = frame[frame.range == _range(low, high)]
        parts = []
        for law in (POISSON_LAW, *ROUGH_LAWS):
            column = f"Δn {law}"
            if column not in of_range:
                continue
            for boundary, group in of_range.dropna(subset=[column]).groupby("boundary"):
                parts.extend(_effect_text(row, law, boundary) for _, row in _largest_per_nu(group).iterrows())
        if parts:
            ranges.append(f"{_range(low, high)}: " + "; ".join(parts))
    if not ranges:
        return "Assemblies: no seed-paired law run over the paper's ranges in these results."
    return "Assemblies (seed-paired Δn ± its standard error), " + "; ".join(ranges) + "."


def fem_line(fem: pandas.DataFrame) -> str:
    """The package FEM's n against the paper's Abaqus n at nu = 0.01 and 0.49, both ranges."""
    if fem.empty:
        return "FEM: the package's FEniCSx reference is not generated (./run_all.sh --target fem)."
    parts = []
    for nu in (0.01, 0.49):
        for low, high in RANGES_PA:
            rows = fem[np.isclose(fem.poisson_ratio, nu) & np.isclose(fem.sigma_min_pa, low)
                       & np.isclose(fem.sigma_max_pa, high)]
            published = published_exponent("fem", nu, low, high)
            if rows.empty or published is None:
                continue
            package = float(rows.exponent_curve.iloc[0])
            parts.append(f"ν = {nu:g}, {_range(low, high)}: {package:.4f} against {published:.4f} "
                         f"({package - published:+.4f})")
    return ("FEM: the package's single grain against the published Abaqus n, " + "; ".join(parts) + "."
            if parts else "FEM: no range in common with the published values.")


def bulk_lines(packings) -> list[str]:
    """The wall effect and the jamming check, where these results hold their runs (else nothing: a target without
    them keeps its first screen)."""
    lines = []
    samples = wall_effect_samples(packings)
    if not samples.empty:
        lines.append("Walls against the bulk (frictionless Hertz, seed-paired): "
                     + wall_effect_sentences(wall_effect_table(samples)))
    summary = jamming_summary(jamming_fits(periodic_check_table(packings), packings))
    if not summary.empty:
        lines.append("Jamming in the periodic cell: " + jamming_sentences(summary))
    return lines


def summary_section(results, exponents: pandas.DataFrame) -> list[str]:
    """The markdown of the first screen."""
    packings = [(t, s) for t, s in results if s.get("kind", "dem") == "dem" and "case" in s and "packing" in t]
    samples = g0_study.g0_samples(packings)
    g0 = (g0_study.answer_sentences(g0_study.g0_exponents(samples), g0_study.law_effects(samples))
          if not samples.empty else "G0: no run with a G0 in these results (cases/large/g0_*.toml).")
    lines = [single_grain_line(exponents), assembly_line(poisson_and_roughness_effects(exponent_table(packings))),
             *bulk_lines(packings), "G0 against the laboratory: " + g0, fem_line(package_fem_table("fem_exponents.csv"))]
    return ["## The answers at a glance\n", "Computed from this report's own tables (sections below).\n",
            *[f"- {line}" for line in lines], ""]
