"""The candidates for the package FEM's distance from the published Abaqus exponents, one at a time (issue "The
Poisson-effect study, reproduced", part 1; docs/fem.md, "Candidates"): each reruns the study's single-grain case
(cases/fem/single_grain.toml, 20 levels per range) at the two Poisson ratios the paper published, nu = 0.01 and
0.49, with one setting changed from the study's (neo-Hookean, displacement P2, penalty factor 1e4):

* ``hencky``: Hencky's hyperelastic log-strain material (Kirchhoff stress = D : ln V);
* ``cauchy_log_strain``: Abaqus' linear elasticity under NLGEOM (Cauchy stress = D : ln V, hypoelastic);
* ``mixed``: neo-Hookean with a P1 pressure field (Taylor-Hood), against volumetric locking;
* ``penalty_div10``: the contact penalty ten times softer. The penalty's error in K0 goes as 1/k, so the study's
  distance from the hard (direct) contact Abaqus enforces is a ninth of this candidate's change. Ten times
  stiffer was tried first: Newton then stalls at the residual floor (1.9e-9 N against a 1.4e-9 N tolerance at
  0.14 MPa) or fails from rest, so levels go missing;
* ``cauchy_log_strain_far_half``: the Abaqus material with the far-field elements halved (R/10), 50-200 MPa only:
  the paper's octant (15 484 bricks) is far finer away from the contacts than the study's R/5;
* ``neo_hookean_one_mesh``, ``cauchy_log_strain_one_mesh``: 50-200 MPa on one mesh along one load path (fem.load_path),
  as the paper loads its one mesh, instead of a fresh mesh per level;
* ``jaumann_one_mesh``: Abaqus' *Elastic under NLGEOM as Abaqus integrates it, the Jaumann rate of the Cauchy stress
  (Hughes-Winget increments), on that path: paired with ``cauchy_log_strain_one_mesh`` (same mesh, same law on a
  path whose axes do not turn), it isolates the rate form; ``jaumann_one_mesh_substeps2`` halves every increment.

Each candidate's ``baseline`` (BASELINES; default the study) is the run it changes one setting of, and
``curve_minus_baseline`` the paired difference.

    /usr/bin/python3 -m benchmarks.fem_candidates --run [--jobs 2] [NAME ...]  # ~15-35 min per candidate and nu
    /usr/bin/python3 -m benchmarks.fem_candidates                           # table only, from the runs' files

The runs go to benchmarks/results/fem_candidates/<name>/ (level CSV + JSON sidecar per nu, as fem.run writes);
the table, both exponent estimators of fem.postprocess beside the study's (reference/fem_package/) and the
published values, to benchmarks/results/fem_candidates.csv.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from analysis.records import write_rows_atomic
from analysis.reference import PACKAGE_FEM_DIR
from fem.postprocess import exponents

REPOSITORY = Path(__file__).resolve().parents[1]
RESULTS = REPOSITORY / "benchmarks" / "results"
RUNS = RESULTS / "fem_candidates"
NUS = (0.01, 0.49)
CANDIDATES = {"hencky": ["--material", "hencky"],
              "cauchy_log_strain": ["--material", "cauchy_log_strain"],
              "mixed": ["--formulation", "mixed"],
              "penalty_div10": ["--penalty-factor", "1e3"],
              "cauchy_log_strain_far_half": ["--material", "cauchy_log_strain", "--far-size-fraction", "0.1",
                                             "--range", "1"],
              "neo_hookean_one_mesh": ["--one-mesh", "--range", "1"],
              "cauchy_log_strain_one_mesh": ["--material", "cauchy_log_strain", "--one-mesh", "--range", "1"],
              "jaumann_one_mesh": ["--material", "jaumann", "--one-mesh", "--range", "1"],
              "jaumann_one_mesh_substeps2": ["--material", "jaumann", "--one-mesh", "--substeps", "2", "--range", "1"]}
STUDY = "neo_hookean (study)"
# The run each candidate changes one setting of (default: the study), for the paired column curve_minus_baseline.
BASELINES = {"cauchy_log_strain_far_half": "cauchy_log_strain", "cauchy_log_strain_one_mesh": "cauchy_log_strain",
             "jaumann_one_mesh": "cauchy_log_strain_one_mesh", "jaumann_one_mesh_substeps2": "jaumann_one_mesh"}
COLUMNS = ["candidate", "poisson_ratio", "range_index", "sigma_min_pa", "sigma_max_pa", "n_levels",
           "exponent_curve", "exponent_tangent", "exponent_curve_stderr", "published_fem_exponent",
           "curve_minus_published",
           "curve_minus_study", "baseline", "curve_minus_baseline", "wall_seconds"]


def run_one(name: str, nu: float) -> int:
    """One candidate at one nu, single-threaded and niced; the log beside its outputs."""
    out = RUNS / name
    out.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, "-m", "fem.run", "--study", "--nu", f"{nu:g}", "--out", str(out), *CANDIDATES[name]]
    with open(out / f"run_nu{nu:g}.log", "w", encoding="utf-8") as log:
        return subprocess.call(["nice", "-n", "10", *command], cwd=REPOSITORY, stdout=log, stderr=subprocess.STDOUT,
                               env={**os.environ, "OMP_NUM_THREADS": "1"})


def run_seconds(directory: Path, nu: float) -> float:
    """The run's wall time, both ranges [s] (its sidecar)."""
    sidecar = directory / f"fem_single_grain__poisson_ratio{nu:g}.json"
    return round(json.loads(sidecar.read_text(encoding="utf-8"))["wall_seconds"], 1)


def table() -> list[dict]:
    """Every candidate's exponents (and the study's) at nu = 0.01 and 0.49, against the study and the paper."""
    curves: dict[str, dict] = {}
    rows = []
    for name, directory in [(STUDY, PACKAGE_FEM_DIR), *((name, RUNS / name) for name in CANDIDATES)]:
        if not directory.is_dir():
            continue
        for row in exponents(directory)[0]:
            key = (row["poisson_ratio"], row["range_index"])
            if row["poisson_ratio"] not in NUS:
                continue
            curves.setdefault(name, {})[key] = row["exponent_curve"]
            published = row["published_fem_exponent"]
            baseline = BASELINES.get(name, STUDY) if name != STUDY else ""
            base_curve = curves.get(baseline, {}).get(key)
            rows.append({"candidate": name, **{k: row[k] for k in COLUMNS[1:10]},
                         "curve_minus_published": "" if published == "" else row["exponent_curve"] - published,
                         "curve_minus_study": row["exponent_curve"] - curves[STUDY][key],
                         "baseline": baseline,
                         "curve_minus_baseline": "" if base_curve is None else row["exponent_curve"] - base_curve,
                         "wall_seconds": run_seconds(directory, row["poisson_ratio"])})
    return rows


def markdown(rows: list[dict]) -> str:
    lines = ["| candidate | nu = 0.01, 0.1-100 MPa | nu = 0.01, 50-200 MPa | nu = 0.49, 0.1-100 MPa | "
             "nu = 0.49, 50-200 MPa |", "|---|---|---|---|---|"]
    cells: dict[str, dict] = {}
    for row in rows:
        cells.setdefault(row["candidate"], {})[(row["poisson_ratio"], row["range_index"])] = row
    published = {key: row["published_fem_exponent"] for cand in cells.values() for key, row in cand.items()}
    order = [(0.01, 0), (0.01, 1), (0.49, 0), (0.49, 1)]
    lines.append("| published Abaqus | " + " | ".join(f"{published.get(k, '')}" for k in order) + " |")
    for name, cand in cells.items():
        texts = []
        for key in order:
            row = cand.get(key)
            texts.append("" if row is None else f"{row['exponent_curve']:.4f} ({row['curve_minus_published']:+.4f})")
        lines.append(f"| {name} | " + " | ".join(texts) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", action="store_true", help="run the candidates before tabulating")
    parser.add_argument("--jobs", type=int, default=1, help="candidate runs at once (one core each)")
    parser.add_argument("names", nargs="*", choices=[[], *CANDIDATES], help="candidates to run (default: all)")
    args = parser.parse_args(argv)
    if args.run:
        jobs = [(name, nu) for name in (args.names or CANDIDATES) for nu in NUS]
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            codes = list(pool.map(lambda job: run_one(*job), jobs))
        for (name, nu), code in zip(jobs, codes):
            print(f"{name} nu = {nu:g}: exit {code}", flush=True)
    rows = table()
    write_rows_atomic(RESULTS / "fem_candidates.csv", rows, COLUMNS)
    print(markdown(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
