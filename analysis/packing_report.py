"""Report sections for assemblies (lattices and random packings), drawn only from run files.

    sections = build_packing_report(results, report_dir)   # list of markdown strings

``results`` is what :func:`analysis.report.load_results` returns: (level table, sidecar) per run. Writes
``report_dir/g0_exponents.csv`` and ``report_dir/packing_*.png``; the sections answer:

* does the Poisson effect (lateral extension) change n in assemblies as much as in one grain?
* how does roughness compare?
* how close are assemblies to effective-medium theory (K_DEM / K_EMT against sigma')?
* G0 and its exponent m beside K0 and n; fabric (porosity, Z, rattlers, wall contacts); size series.
"""
from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pandas

from analysis import records
from analysis.fitting import fit_power_law
from analysis.tables import markdown_table

G0_COLUMNS = ["packing", "law", "nu", "sigma_min_Pa", "sigma_max_Pa", "n_levels", "m", "m_stderr", "r2",
              "n", "G0_over_K0_at_sigma_min", "G0_over_G_EMT_at_sigma_min"]
POISSON_LAW = "tatara+lateral_extension"
DELTA_LAWS = (POISSON_LAW, "hertz+rough_power", "tatara+rough_power+lateral_extension")  # against Hertz
REARRANGEMENT_RATIO = 0.3  # K_DEM / K_EMT below this: the packing rearranged during the probe


def _family(packing: str) -> str:
    """'random_mono_N1000' -> 'random_mono'; 'simple_cubic_k3_N27' -> 'simple_cubic'; 'fcc_m2_N63' -> 'fcc'."""
    if packing == "single_grain":
        return packing
    parts = packing.split("_")
    keep = [p for p in parts if not (p[:1] in "kmN" and p[1:].isdigit())]
    return "_".join(keep)


def _grain_exponent(sidecar: dict, levels: pandas.DataFrame, hertz: bool = False) -> float:
    """n of the analytic single grain (analysis.single_grain) with the run's law (or Hertz), nu, probe, R, on
    the run's own stress levels: the single-grain reference of a packing row on the same grid."""
    try:
        from analysis import single_grain
        from analysis.contact.law import make_law

        case = sidecar["case"]
        nu = case["material"]["poisson_ratio"]
        table = {"base": "hertz", "lateral_extension": False, "roughness": "none"} if hertz else case["law"]
        law = make_law(table, 2.0 * case["material"]["shear_modulus_pa"] * (1.0 + nu), nu)
        stresses = levels.sigma_target_pa.to_numpy()
        curve = single_grain.reference_curve(law, stresses, case["packing"]["radius_m"],
                                             case["loading"]["probe_relative_size"])
        return fit_power_law(curve["effective_stress_pa"], curve["bulk_modulus_pa"]).exponent
    except Exception:  # noqa: BLE001 - a reference that cannot be computed is left out
        return float("nan")


def exponent_table(results) -> pandas.DataFrame:
    rows = []
    for table, sidecar in results:
        ranges = sidecar["case"]["loading"]["ranges"]
        for range_index, levels in table.groupby("range_index"):
            if len(levels) < 3:
                continue
            stress_range = ranges[int(range_index)]
            rearranged = 0
            if "emt_bulk_modulus_pa" in levels:
                # a frictionless packing near jamming can rearrange between its probes (an irreversible jump of
                # the volume): K collapses to a few % of EMT. Such levels are not elastic moduli: left out of n.
                jumped = (levels.bulk_modulus_pa / levels.emt_bulk_modulus_pa < REARRANGEMENT_RATIO).to_numpy()
                rearranged = int(jumped.sum())
                if rearranged and len(levels) - rearranged >= 3:
                    levels = levels[~jumped]
            fit = fit_power_law(levels.effective_stress_pa, levels.bulk_modulus_pa)
            row = {"packing": levels.packing.iloc[0], "family": _family(levels.packing.iloc[0]),
                   "rearranged_levels": rearranged, "grain_n": _grain_exponent(sidecar, levels),
                   "grain_n_hertz": _grain_exponent(sidecar, levels, hertz=True),
                   "law": levels.law.iloc[0], "nu": float(levels.poisson_ratio.iloc[0]),
                   "range": f"{stress_range['sigma_min_pa'] / 1e6:g}–{stress_range['sigma_max_pa'] / 1e6:g} MPa",
                   "range_index": int(range_index), "n": fit.exponent, "n_stderr": fit.exponent_stderr,
                   "n_grains": int(sidecar.get("n_grains", 1)),
                   "seed": int(sidecar["case"].get("packing", {}).get("seed", 1)),
                   "wall_seconds": float(sidecar.get("wall_seconds_total", float("nan")))}
            if "emt_bulk_modulus_pa" in levels:
                ratio = levels.bulk_modulus_pa / levels.emt_bulk_modulus_pa
                row.update({"K/K_EMT_low": float(ratio.iloc[0]), "K/K_EMT_high": float(ratio.iloc[-1])})
            rows.append(row)
    return pandas.DataFrame(rows)


def poisson_and_roughness_effects(exponents: pandas.DataFrame) -> pandas.DataFrame:
    """Per packing, nu and range: Delta n = n(law) - n(hertz) for the Poisson-corrected and the rough laws.

    Differences are taken seed by seed (with the Hertz preparation, both laws of one seed start from the
    same packing, so the difference is paired) and then averaged over the seeds; ``seeds`` says how many,
    and ``± Δn <law>`` is the standard error of that mean (NaN for one seed).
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
                per_seed.append({"packing": packing, "seed": seed, "nu": nu, "range": range_label, "law": law,
                                 "n_hertz": by_law["hertz"], "dn": n - by_law["hertz"],
                                 "grain_dn": grain.get(law, float("nan"))})
    if not per_seed:
        return pandas.DataFrame()
    frame = pandas.DataFrame(per_seed)
    rows = []
    for (packing, nu, range_label), group in frame.groupby(["packing", "nu", "range"]):
        hertz = group.drop_duplicates("seed").n_hertz
        row = {"packing": packing, "nu": nu, "range": range_label, "seeds": int(hertz.size),
               "n_hertz": float(hertz.mean())}
        for law, of_law in group.dropna(subset=["law"]).groupby("law"):
            row[f"Δn {law}"] = float(of_law.dn.mean())
            row[f"± Δn {law}"] = float(of_law.dn.std(ddof=1) / np.sqrt(len(of_law))) if len(of_law) > 1 \
                else float("nan")
            if packing != "single_grain":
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
                     "fit stderr (mean)": float(group.n_stderr.mean()),
                     "run time per seed [s]": float(group.wall_seconds.mean()) if "wall_seconds" in group
                     else float("nan")})
    frame = pandas.DataFrame(rows)
    return frame.sort_values(["law", "range", "N"]).reset_index(drop=True) if not frame.empty else frame


def answers(exponents: pandas.DataFrame, effects: pandas.DataFrame) -> list[str]:
    """Short numeric answers to the three questions, computed from the tables (nu = 0.2 where available)."""
    lines = []
    if effects.empty:
        return lines
    for range_label, group in effects.groupby("range"):
        for column, name in ((f"Δn {POISSON_LAW}", "Poisson correction (Tatara + lateral extension)"),
                             ("Δn hertz+rough_power", "roughness (rough_power)"),
                             ("Δn tatara+rough_power+lateral_extension", "roughness + Poisson correction")):
            if column not in group:
                continue
            parts = []
            for row in group[(group.packing != "single_grain") & np.isclose(group.nu, 0.2)].itertuples():
                value = group.loc[row.Index, column]
                reference = group.loc[row.Index, "grain " + column] if "grain " + column in group else np.nan
                if np.isfinite(value):
                    ratio = f", {value / reference:.2f}x" if np.isfinite(reference) and abs(reference) > 1e-3 else ""
                    error = group.loc[row.Index, "± " + column] if "± " + column in group else np.nan
                    spread = f" ± {error:.4f} over {group.loc[row.Index, 'seeds']} seeds" if np.isfinite(error) else ""
                    parts.append(f"{row.packing} {value:+.4f}{spread} (single grain on the same levels "
                                 f"{reference:+.4f}{ratio})")
            if parts:
                lines.append(f"* {range_label}, ν = 0.2, {name}: " + "; ".join(parts) + ".")
    if "K/K_EMT_low" in exponents:
        emt = exponents.dropna(subset=["K/K_EMT_low"])
        emt = emt[(emt.law == "hertz") & (emt.range_index == 0)]
        if not emt.empty:
            lines.append("* K_DEM/K_EMT (Hertz, lowest → highest level of 0.1–100 MPa): " + "; ".join(
                f"{row.packing} ν={row.nu:g}: {emt.loc[row.Index, 'K/K_EMT_low']:.2f} → "
                f"{emt.loc[row.Index, 'K/K_EMT_high']:.2f}" for row in emt.itertuples()) + ".")
    return lines


def g0_table(results) -> pandas.DataFrame:
    rows = []
    for table, sidecar in results:
        if "shear_modulus_pa" not in table or not np.isfinite(table.shear_modulus_pa).any():
            continue
        ranges = sidecar["case"]["loading"]["ranges"]
        for range_index, levels in table.groupby("range_index"):
            levels = levels[np.isfinite(levels.shear_modulus_pa) & (levels.shear_modulus_pa > 0)]
            if len(levels) < 3:
                continue
            stress_range = ranges[int(range_index)]
            shear = fit_power_law(levels.effective_stress_pa, levels.shear_modulus_pa)
            bulk = fit_power_law(levels.effective_stress_pa, levels.bulk_modulus_pa)
            rows.append({"packing": levels.packing.iloc[0], "law": levels.law.iloc[0],
                         "nu": float(levels.poisson_ratio.iloc[0]), "sigma_min_Pa": stress_range["sigma_min_pa"],
                         "sigma_max_Pa": stress_range["sigma_max_pa"], "n_levels": shear.n_levels,
                         "m": shear.exponent, "m_stderr": shear.exponent_stderr, "r2": shear.r_squared,
                         "n": bulk.exponent,
                         "G0_over_K0_at_sigma_min": float(levels.shear_modulus_pa.iloc[0]
                                                          / levels.bulk_modulus_pa.iloc[0]),
                         "G0_over_G_EMT_at_sigma_min": float(levels.shear_modulus_pa.iloc[0]
                                                             / levels.emt_shear_modulus_pa.iloc[0])
                         if "emt_shear_modulus_pa" in levels else float("nan")})
    return pandas.DataFrame(rows, columns=G0_COLUMNS)


def fabric_table(results) -> pandas.DataFrame:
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
    # one row pair per packing (its first law/nu): fabric hardly depends on the law
    first = frame.drop_duplicates(["packing", "level"])
    return first.reset_index(drop=True)


SIZE_SERIES_STRESS_PA = (1.0e5, 1.0e7)  # the levels every size-series source has (0.1-10 MPa)


def size_series(results) -> pandas.DataFrame:
    """K0 and n against N for random mono Hertz packings at nu = 0.2, fitted on the same levels for every N.

    Sources: cases/large/packing_size_series.toml (seed 1, 0.1-10 MPa) and the seed-spread Hertz runs (seeds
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


def delta_n_figure(effects: pandas.DataFrame, report_dir: Path) -> Path | None:
    """Delta n = n(law) - n(hertz) per packing at nu = 0.2 (bars, with the seed standard error where there is
    one) beside the analytic single grain's Delta n on the same levels (black ticks), one panel per range."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if effects.empty:
        return None
    chosen = effects[np.isclose(effects.nu, 0.2)]
    ranges = sorted(chosen.range.unique())
    if not ranges:
        return None
    figure, axes = plt.subplots(1, len(ranges), figsize=(5.5 * len(ranges), 4), squeeze=False)
    width = 0.8 / len(DELTA_LAWS)
    for axis, range_label in zip(axes[0], ranges):
        part = chosen[chosen.range == range_label].reset_index(drop=True)
        x = np.arange(len(part))
        for index, law in enumerate(DELTA_LAWS):
            column = f"Δn {law}"
            if column not in part:
                continue
            offset = (index - (len(DELTA_LAWS) - 1) / 2) * width
            error = part.get(f"± {column}", pandas.Series(np.nan, index=part.index)).fillna(0.0)
            axis.bar(x + offset, part[column], width, yerr=error, capsize=2, label=law)
            grain = part.get(f"grain {column}")
            if grain is not None:
                axis.plot(x + offset, grain, "k_", ms=12, mew=2)
        axis.set_xticks(x)
        axis.set_xticklabels(part.packing, rotation=30, ha="right", fontsize=7)
        axis.axhline(0.0, color="0.5", lw=0.5)
        axis.set_title(f"{range_label}, ν = 0.2 (black: single grain, same levels)", fontsize=8)
        axis.set_ylabel("Δn = n(law) − n(Hertz)")
        axis.grid(True, axis="y", lw=0.3)
    axes[0][0].legend(fontsize=6)
    return _save(figure, report_dir / "packing_delta_n.png")


def _figures(results, report_dir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    assemblies = [(t, s) for t, s in results if "emt_bulk_modulus_pa" in t]
    if not assemblies:
        return paths
    figure, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for table, sidecar in assemblies:
        if table.law.iloc[0] != "hertz":
            continue
        label = f"{table.packing.iloc[0]} ν={table.poisson_ratio.iloc[0]:g}"
        first = table[table.range_index == 0]
        axes[0].semilogx(first.effective_stress_pa, first.bulk_modulus_pa / first.emt_bulk_modulus_pa, "o-", ms=3,
                         label=label)
        axes[1].semilogx(first.effective_stress_pa, first.coordination_number, "o-", ms=3, label=label)
    axes[0].set_ylabel("K_DEM / K_EMT")
    axes[1].set_ylabel("Z (mechanical, rattlers excluded)")
    for axis in axes:
        axis.set_xlabel("σ′ [Pa]")
        axis.grid(True, which="both", lw=0.3)
        if axis.get_legend_handles_labels()[0]:
            axis.legend(fontsize=6)
    paths.append(_save(figure, report_dir / "packing_emt_ratio.png"))

    figure, axis = plt.subplots(figsize=(5, 3.8))
    for table, sidecar in assemblies:
        fabric_file = sidecar.get("fabric_file")
        if not fabric_file or table.law.iloc[0] != "hertz" or not table.packing.iloc[0].startswith("random"):
            continue
        path = Path(sidecar.get("_csv_path", "")).with_name(fabric_file)
        if not path.exists():  # analysis.report passes no paths: the case's own results directory
            path = (records.REPOSITORY_ROOT / sidecar["case"]["outputs"]["directory"] / sidecar["case_name"]
                    / fabric_file)
        if not path.exists():
            continue
        levels = json.loads(path.read_text())["levels"]
        level = levels[len(levels) // 2]
        histogram = level["force_distribution"]
        if not histogram["edges"]:
            continue
        centres = 0.5 * (np.array(histogram["edges"][1:]) + np.array(histogram["edges"][:-1]))
        axis.semilogy(centres, np.array(histogram["density"]) + 1e-6, "-",
                      label=f"{table.packing.iloc[0]} σ′={level['sigma_target_pa'] / 1e6:.3g} MPa")
    axis.set_xlabel("f / <f>")
    axis.set_ylabel("P(f / <f>)")
    axis.grid(True, which="both", lw=0.3)
    if axis.get_legend_handles_labels()[0]:
        axis.legend(fontsize=6)
    paths.append(_save(figure, report_dir / "packing_force_distribution.png"))
    return paths


def _save(figure, path: Path) -> Path:
    import matplotlib.pyplot as plt

    temporary = path.with_name(f".{path.stem}.tmp{path.suffix}")
    figure.savefig(temporary, dpi=130, bbox_inches="tight")
    plt.close(figure)
    temporary.replace(path)
    return path


def build_packing_report(results, report_dir: Path) -> list[str]:
    """Markdown sections on assemblies; writes g0_exponents.csv and packing figures into ``report_dir``."""
    report_dir = Path(report_dir)
    # DEM level tables only (FEM and analytic runs have other sidecars)
    results = [(t, s) for t, s in results if "case" in s and "packing" in t and "bulk_modulus_pa" in t
               and s.get("kind", "dem") == "dem"]
    exponents = exponent_table(results)
    if exponents.empty or (exponents.packing == "single_grain").all():
        return ["\n## Assemblies\n", "(no packing runs under results/: run ./run_all.sh cases/packing_*.toml)\n"]
    g0 = g0_table(results)
    buffer = io.StringIO()
    g0.to_csv(buffer, index=False, float_format="%.6g")
    records._atomic_write_text(report_dir / "g0_exponents.csv", buffer.getvalue())  # noqa: SLF001
    effects = poisson_and_roughness_effects(exponents)
    spread = seed_spread(exponents)
    fabric = fabric_table(results)
    sizes = size_series(results)
    figures = _figures(results, report_dir)
    delta_figure = delta_n_figure(effects, report_dir)
    if delta_figure is not None:
        figures.insert(0, delta_figure)
    columns = ["packing", "law", "nu", "range", "n", "n_stderr", "rearranged_levels"] + [
        c for c in ("K/K_EMT_low", "K/K_EMT_high") if c in exponents]
    summary = answers(exponents, effects)
    sections = [
        "\n## Assemblies: answers in numbers\n",
        "Δn = n(law) − n(hertz) in each packing, beside the analytic single grain's Δn on the same stress levels "
        "(same law, ν, probe) and their ratio; "
        "K_DEM/K_EMT from the tables below.\n",
        "\n".join(summary) if summary else "(not enough runs yet)",
        "\n## Assemblies: stress exponents of every packing and law\n",
        "Lattices (simple cubic, FCC) and random packings in the same six servo walls as the single grain; "
        "σ′ is the mean wall stress, K0 the probe secant. K/K_EMT is the DEM bulk modulus over effective-medium "
        "theory φZ(1−x_r)k_n⟨l²⟩/(24π⟨R³⟩) (`analysis/effective_medium.py`) at the lowest and highest level. "
        "'rearranged_levels': levels where K_DEM/K_EMT < 0.3 — the frictionless packing rearranged between its "
        "probes (the volume jumped irreversibly), so the secant is no elastic modulus; they are left out of n here "
        "(report/exponents.csv keeps every level).\n",
        markdown_table(exponents[exponents.packing != "single_grain"].sort_values(
            ["range_index", "packing", "law", "nu"])[columns]),
        "\n### Does the Poisson effect change n in assemblies as much as in one grain? How does roughness compare?\n",
        "Δn = n(law) − n(hertz) for the same packing, ν and stress range (each packing on its own level grid; "
        "the single-grain rows use the single-grain cases' grid). For the single grain the Poisson "
        "correction (Tatara + lateral extension) is the reference effect; a simple cubic lattice repeats it "
        "exactly (each grain is a single grain between symmetry planes), while in FCC and random packings each "
        "grain has 12 or ~6 contacts at other angles, so the lateral extension of one contact loads its "
        "neighbours differently (sin²θ weighting) and the change of n is diluted or amplified accordingly.\n",
        markdown_table(effects) if not effects.empty else "(no packing has both hertz and another law)",
        "\n### Fabric at the lowest and highest level\n",
        "Porosity of the box, mechanical coordination number Z = (2N_gg + N_gw)/N_mech over non-rattlers "
        "(grains with < 4 contacts removed iteratively), rattler fraction, fraction of contacts on walls, "
        "force statistics over grain contacts, the Love–Weber stress (with the wall contacts' arms) relative to the "
        "wall stress (an equilibrium check), and K/K_EMT.\n",
        markdown_table(fabric, "{:.4g}") if not fabric.empty else "(no fabric columns)",
        "\n### Shear modulus G0 and its exponent m\n",
        "From deviatoric strain probes ε_xx = −ε_yy (z walls held), `report/g0_exponents.csv`.\n",
        markdown_table(g0, "{:.4g}") if not g0.empty else "(no run with packing.shear_probe = true)",
    ]
    if not spread.empty:
        sections += ["\n### Sample-to-sample spread of n across seeds\n",
                     "Random packings of the same N and law from different makeCloud seeds "
                     "(cases/large/packing_seed_spread_*.toml): the spread of n between samples against the fit's "
                     "own standard error and the run time of one sample (both ranges, with other jobs on the "
                     "machine: an upper bound). Differences between laws are paired by seed (same Hertz-prepared "
                     "packing), which is why their standard errors above are smaller than this spread.\n",
                     markdown_table(spread, "{:.4g}")]
    if not sizes.empty:
        sections += ["\n### Boundary effects: size series\n",
                     "Random monodisperse Hertz packings, ν = 0.2: K0 and n on the same levels (0.1–10 MPa) for "
                     "every N, averaged over the seeds available (cases/large/packing_size_series.toml, seed 1; "
                     "cases/large/packing_seed_spread_hertz.toml, seeds 1–4; 'n seed sd' is the spread between "
                     "them). The wall-contact fraction falls like N^(-1/3).\n",
                     markdown_table(sizes, "{:.4g}")]
    sections += ["\n### Figures\n", *[f"![{path.stem}]({path.name})\n" for path in figures]]
    return sections


def main() -> None:
    import argparse

    from analysis.report import load_results

    parser = argparse.ArgumentParser(description="Print the packing sections of the report.")
    parser.add_argument("--results", default=str(records.REPOSITORY_ROOT / "results"))
    parser.add_argument("--report", default=str(records.REPOSITORY_ROOT / "report"))
    args = parser.parse_args()
    results = []
    for path in records.find_runs(Path(args.results)):
        table, sidecar = records.read_run(path)
        sidecar["_csv_path"] = str(path)
        results.append((table, sidecar))
    print("\n".join(build_packing_report(results, Path(args.report))))


if __name__ == "__main__":
    main()
