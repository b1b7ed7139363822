"""Lateral extension U(F, nu) of a sphere under a diametral pair of plate forces, from the FEM.

``fem_lateral_extension(force_n, radius_m, young_pa, poisson)`` has the signature of
:func:`analysis.contact.lateral_extension.radial_expansion` (paper Eq. 6.1) so that the DEM's
Poisson-corrected law can take either as its U source. It returns

    U = ratio(nu, F / (E R^2)) * U_Eq6.1(F)

with ``ratio`` tabulated in ``reference/fem_package/fem_lateral_extension_table.csv``: at zero
load the linear-elastic point-load limit (Legendre series, fem.sphere_series, checked against a
linear traction FEM to 1e-4), then the neo-Hookean contact FEM at total strains 0.25-5 %
(fem.uniaxial). Interpolation: linear in x = (F / (E R^2))^(2/3) (~ strain) between tabulated
loads, clamped above the largest; linear in nu between the six tabulated nu, clamped to
[0.01, 0.49]. Only numpy is needed (no FEniCSx) to evaluate it.
"""
from __future__ import annotations

import csv
import functools
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

TABLE_PATH = Path(__file__).resolve().parents[1] / "reference" / "fem_package" / "fem_lateral_extension_table.csv"
TABLE_COLUMNS = ["poisson_ratio", "load_parameter", "total_strain", "source", "u_over_equation_6_1",
                 "u_coefficient"]


@functools.lru_cache(maxsize=4)
def load_table(path: str | Path = TABLE_PATH) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """{nu: (x = load_parameter^(2/3), ratio)} sorted by x."""
    table: dict[float, list[tuple[float, float]]] = {}
    with Path(path).open(newline="", encoding="utf-8") as handle:
        for row in csv.DictReader(handle):
            nu = float(row["poisson_ratio"])
            table.setdefault(nu, []).append((float(row["load_parameter"]) ** (2.0 / 3.0),
                                             float(row["u_over_equation_6_1"])))
    return {nu: (np.array([p[0] for p in sorted(points)]), np.array([p[1] for p in sorted(points)]))
            for nu, points in sorted(table.items())}


def extension_ratio(load_parameter: ArrayLike, poisson: ArrayLike, path: str | Path = TABLE_PATH) -> np.ndarray:
    """U_FEM / U_Eq6.1 at F / (E R^2) = ``load_parameter`` and Poisson's ratio ``poisson``."""
    table = load_table(str(path))
    nus = np.array(list(table))
    x = np.clip(np.asarray(load_parameter, dtype=float), 0.0, None) ** (2.0 / 3.0)
    nu = np.clip(np.asarray(poisson, dtype=float), nus[0], nus[-1])
    x, nu = np.broadcast_arrays(x, nu)
    per_nu = np.stack([np.interp(x, *table[value]) for value in nus])  # (n_nu, ...)
    index = np.clip(np.searchsorted(nus, nu, side="right") - 1, 0, len(nus) - 2)
    weight = (nu - nus[index]) / (nus[index + 1] - nus[index])
    low = np.take_along_axis(per_nu, index[None, ...], axis=0)[0]
    high = np.take_along_axis(per_nu, (index + 1)[None, ...], axis=0)[0]
    return (1.0 - weight) * low + weight * high


def fem_lateral_extension(force_n: ArrayLike, radius_m: ArrayLike, young_pa: ArrayLike,
                          poisson: ArrayLike) -> np.ndarray:
    """U(R) [m]: outward radial displacement of the equator under a diametral pair F, from the FEM."""
    from analysis.contact.lateral_extension import radial_expansion

    force = np.asarray(force_n, dtype=float)
    load = force / (np.asarray(young_pa, dtype=float) * np.asarray(radius_m, dtype=float) ** 2)
    return extension_ratio(load, poisson) * radial_expansion(force_n, radius_m, young_pa, poisson)


def build_table(uniaxial_csv: Path, check_csv: Path, out: Path = TABLE_PATH) -> None:
    """Write the table from fem_uniaxial.csv (neo-Hookean contact FEM) and the series rows of
    fem_lateral_extension_check.csv (the zero-load limit)."""
    from analysis.records import write_rows_atomic

    rows = []
    with Path(check_csv).open(newline="", encoding="utf-8") as handle:
        for row in csv.DictReader(handle):
            if row["method"] == "series_point_load":
                nu = float(row["poisson_ratio"])
                ratio = float(row["over_equation_6_1"])
                rows.append({"poisson_ratio": nu, "load_parameter": 0.0, "total_strain": 0.0,
                             "source": "linear_series_point_load", "u_over_equation_6_1": ratio,
                             "u_coefficient": float(row["displacement_per_force_m_n"])})
    with Path(uniaxial_csv).open(newline="", encoding="utf-8") as handle:
        for row in csv.DictReader(handle):
            force, young, radius = float(row["wall_force_n"]), float(row["young_modulus_pa"]), float(row["radius_m"])
            rows.append({"poisson_ratio": float(row["poisson_ratio"]), "load_parameter": force / (young * radius ** 2),
                         "total_strain": float(row["total_strain"]), "source": "neo_hookean_contact_fem",
                         "u_over_equation_6_1": float(row["displacement_over_equation_6_1"]),
                         "u_coefficient": float(row["equator_displacement_m"]) / force})
    rows.sort(key=lambda r: (r["poisson_ratio"], r["load_parameter"]))
    write_rows_atomic(out, rows, TABLE_COLUMNS)
    load_table.cache_clear()


if __name__ == "__main__":
    directory = TABLE_PATH.parent
    build_table(directory / "fem_uniaxial.csv", directory / "fem_lateral_extension_check.csv")
    print(f"wrote {TABLE_PATH}")
