"""Figures of the report, drawn only from run files (level tables and sidecars)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas  # noqa: E402

from analysis.reference import published_exponent  # noqa: E402


def _save(figure, path: Path) -> Path:
    temporary = path.with_name(f".{path.stem}.tmp{path.suffix}")
    figure.savefig(temporary, dpi=130, bbox_inches="tight")
    plt.close(figure)
    temporary.replace(path)
    return path


def k0_curves(results: list[tuple[pandas.DataFrame, dict]], packing: str, range_index: int,
              path: Path) -> Path | None:
    """log-log K0 against sigma' for every law (one panel each) and nu (one colour each).

    The analogue of Constandinou's Figure 6.5 (range 0, 100 kPa-100 MPa) and 6.6 (range 1, 50-200 MPa).
    Dashed lines: slope of the published FEM exponent, drawn through each curve's first point
    (the paper publishes exponents, not the FEM curves).
    """
    curves = [(t[t.range_index == range_index], s) for t, s in results
              if t.packing.iloc[0] == packing and (t.range_index == range_index).any()]
    if not curves:
        return None
    laws = sorted({t.law.iloc[0] for t, _ in curves})
    nus = sorted({float(t.poisson_ratio.iloc[0]) for t, _ in curves})
    colours = dict(zip(nus, plt.cm.viridis(np.linspace(0, 0.9, len(nus)))))
    columns = min(3, len(laws))
    rows = int(np.ceil(len(laws) / columns))
    figure, axes = plt.subplots(rows, columns, figsize=(4.6 * columns, 3.8 * rows), squeeze=False)
    for axis, law in zip(axes.flat, laws):
        for table, sidecar in sorted(curves, key=lambda c: float(c[0].poisson_ratio.iloc[0])):
            if table.law.iloc[0] != law:
                continue
            nu = float(table.poisson_ratio.iloc[0])
            stress, modulus = table.effective_stress_pa.to_numpy(), table.bulk_modulus_pa.to_numpy()
            axis.loglog(stress, modulus, "o-", ms=2.5, lw=1, color=colours[nu], label=f"ν = {nu:g}")
            stress_range = sidecar["case"]["loading"]["ranges"][range_index]
            fem = published_exponent("fem", nu, stress_range["sigma_min_pa"], stress_range["sigma_max_pa"])
            if fem is not None:
                axis.loglog(stress, modulus[0] * (stress / stress[0]) ** fem, "--", lw=0.8, color=colours[nu],
                            label=f"FEM slope n = {fem:.4f} (ν = {nu:g})")
        axis.set_title(f"{packing}: {law}", fontsize=9)
        axis.set_xlabel("σ′ [Pa]")
        axis.set_ylabel("K0 [Pa]")
        axis.grid(True, which="both", lw=0.3)
        axis.legend(fontsize=6)
    for axis in list(axes.flat)[len(laws):]:
        axis.set_visible(False)
    return _save(figure, path)


def draw_all(results: list[tuple[pandas.DataFrame, dict]], report_dir: Path) -> list[Path]:
    paths = []
    packings = sorted({t.packing.iloc[0] for t, _ in results})
    for packing in packings:
        for range_index in (0, 1):
            path = k0_curves(results, packing, range_index, report_dir / f"k0_{packing}_range{range_index}.png")
            if path is not None:
                paths.append(path)
    return paths
