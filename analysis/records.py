"""The file contract between simulation and analysis.

Every run (DEM, analytic or FEM) writes ``<run_id>.csv``, a tidy table with one row
per stress level, and ``<run_id>.json``, a sidecar of provenance (the case as run,
versions, git commit, wall time, steps). Both are written to a temporary name and
renamed, so an interrupted run never leaves a half-written file. Figures and tables
are drawn from these files only.
"""
from __future__ import annotations

import csv
import io
import json
import os
import platform
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Iterable, Mapping

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]
PACKAGE_VERSION = "0.1.0"

# Columns of a level table, in order, with their units (README documents each).
LEVEL_COLUMNS: dict[str, str] = {
    "run_id": "-",
    "packing": "-",
    "law": "-",
    "poisson_ratio": "-",
    "range_index": "-",
    "level_index": "-",
    "sigma_target_pa": "Pa",
    "effective_stress_pa": "Pa",
    "wall_approach_m": "m",
    "wall_force_n": "N",
    "box_volume_m3": "m^3",
    "bulk_modulus_pa": "Pa",
    "bulk_modulus_rel_uncertainty": "-",
    "probe_low_stress_pa": "Pa",
    "probe_high_stress_pa": "Pa",
    "probe_volumetric_strain": "-",
    "steps": "-",
    "wall_seconds": "s",
    "stress_residual": "-",
    "law_residual": "-",
}


def _atomic_write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def write_rows_atomic(path: str | Path, rows: Iterable[Mapping[str, Any]], columns: Iterable[str]) -> None:
    """Write rows as CSV (``repr``-exact floats) to ``path`` via a temporary file and rename."""
    columns = list(columns)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, extrasaction="raise", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({key: (repr(value) if isinstance(value, float) else value) for key, value in row.items()})
    _atomic_write_text(Path(path), buffer.getvalue())


def write_json_atomic(path: str | Path, payload: Mapping[str, Any]) -> None:
    """Write a JSON document via a temporary file and rename."""
    _atomic_write_text(Path(path), json.dumps(payload, indent=2, sort_keys=True, default=str) + "\n")


def git_commit(root: Path = REPOSITORY_ROOT) -> dict[str, Any]:
    """The repository's HEAD commit and whether the work tree had uncommitted changes."""
    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                              check=False, timeout=10).stdout.strip()

    commit = git("rev-parse", "HEAD") or "unknown"
    dirty = bool(git("status", "--porcelain", "--untracked-files=no")) if commit != "unknown" else None
    return {"commit": commit, "dirty": dirty}


def environment_versions() -> dict[str, str]:
    """Versions of the Python stack (YADE's own version is added by the YADE runner)."""
    import numpy
    import scipy

    return {"package": PACKAGE_VERSION, "python": platform.python_version(), "numpy": numpy.__version__,
            "scipy": scipy.__version__, "platform": platform.platform()}


def read_run(csv_path: str | Path) -> tuple["pandas.DataFrame", dict[str, Any]]:  # noqa: F821
    """Load a run's level table and its sidecar."""
    import pandas

    csv_path = Path(csv_path)
    table = pandas.read_csv(csv_path)
    sidecar = json.loads(csv_path.with_suffix(".json").read_text(encoding="utf-8"))
    return table, sidecar


def find_runs(results_dir: str | Path) -> list[Path]:
    """Every run table under a results directory that has its sidecar (complete runs only: an interrupted
    run's ``*.partial.csv`` is not a run yet)."""
    return sorted(path for path in Path(results_dir).rglob("*.csv")
                  if path.with_suffix(".json").exists() and not path.name.endswith(".partial.csv"))
