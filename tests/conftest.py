"""Shared fixtures: YADE runs from the repository root (with it on PYTHONPATH) in a temporary home."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]


def _require(executable: str) -> str:
    path = shutil.which(executable)
    if path is None:
        if os.environ.get("CI"):
            pytest.fail(f"{executable} is not installed; CI must run every YADE test (see .ci/run)")
        pytest.skip(f"{executable} not installed")
    return path


@pytest.fixture(scope="session")
def fem_cache(tmp_path_factory) -> None:
    """FEniCSx and gmsh importable, with the FEniCSx form cache in a temporary folder. dolfinx reads XDG_CACHE_HOME
    when first imported, so it is set before. Without them the FEM tests skip, except in CI, where they fail."""
    if "dolfinx" not in sys.modules:
        os.environ["XDG_CACHE_HOME"] = str(tmp_path_factory.mktemp("fem_cache"))
    for module in ("dolfinx", "gmsh"):
        try:
            pytest.importorskip(module)
        except pytest.skip.Exception:
            if os.environ.get("CI"):
                pytest.fail(f"{module} is not installed; CI must run every FEM test (see .ci/run)")
            raise


@pytest.fixture
def run_yade(tmp_path):
    """Run ``yade -n -x script args`` from the repository root; returns the CompletedProcess (checked)."""

    def run(script: str | Path, *args: str, executable: str = "yade", timeout: float = 120.0):
        yade = _require(executable)
        completed = subprocess.run([yade, "-n", "-x", str(script), *map(str, args)], cwd=REPOSITORY_ROOT,
                                   capture_output=True, text=True, timeout=timeout,
                                   env={**os.environ, "HOME": str(tmp_path), "PYTHONPATH": str(REPOSITORY_ROOT)})
        if completed.returncode != 0:
            raise AssertionError(f"YADE failed ({completed.returncode}):\n{completed.stdout}\n{completed.stderr}")
        return completed

    return run


@pytest.fixture
def run_case(run_yade, tmp_path):
    """Run a case file in YADE into tmp_path/results; returns {run_id: (table, sidecar)}."""
    from analysis import run_tables

    def run(case_file: str | Path, *extra: str):
        results = tmp_path / "results"
        run_yade(REPOSITORY_ROOT / "yade_scripts" / "run_case.py", str(case_file), "--results-dir", str(results),
                 *extra)
        return {json.loads(p.with_suffix(".json").read_text())["run_id"]: run_tables.read_run(p)
                for p in run_tables.find_runs(results)}

    return run


@pytest.fixture
def repository_copy(tmp_path):
    """The repository's tracked files copied to tmp_path/world/repository (a fresh checkout, no results/), with
    a home folder of its own at tmp_path/home: what ./run_all.sh sees on a new machine."""
    tracked = subprocess.run(["git", "ls-files", "-z"], cwd=REPOSITORY_ROOT, capture_output=True, check=True).stdout
    copy = tmp_path / "world" / "repository"
    (tmp_path / "home").mkdir()
    for name in tracked.decode().split("\0"):
        if name and (REPOSITORY_ROOT / name).is_file():
            (copy / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPOSITORY_ROOT / name, copy / name)
    return copy
