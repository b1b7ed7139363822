"""Load the published reference numbers in ``reference/`` (CSV with a ``#`` provenance header)."""
from __future__ import annotations

from pathlib import Path

import pandas

REFERENCE_DIR = Path(__file__).resolve().parents[1] / "reference"


def read_reference(name: str) -> pandas.DataFrame:
    """A reference table by file name, comments skipped."""
    return pandas.read_csv(REFERENCE_DIR / name, comment="#")


def published_exponents() -> pandas.DataFrame:
    """Constandinou & Hanley (2022) exponents: method, poisson_ratio, sigma_min_pa, sigma_max_pa, n, r2_min."""
    return read_reference("constandinou_hanley_2022_exponents.csv")


def published_exponent(method: str, poisson_ratio: float, sigma_min_pa: float, sigma_max_pa: float) -> float | None:
    """The published n for a method ('hertz' or 'fem'), nu and range; None where the paper gives none."""
    table = published_exponents()
    match = table[(table.method == method) & (abs(table.poisson_ratio - poisson_ratio) < 1e-9)
                  & (abs(table.sigma_min_pa / sigma_min_pa - 1) < 1e-9)
                  & (abs(table.sigma_max_pa / sigma_max_pa - 1) < 1e-9)]
    if match.empty or pandas.isna(match.n.iloc[0]):
        return None
    return float(match.n.iloc[0])
