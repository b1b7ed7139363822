"""One load path on one mesh (fem.load_path) on a coarse octant, 1-4 MPa:

* for a total (path-independent) material, the path's last level carries the force a fresh model on the same mesh
  gives at the same approach solved from rest: the increments, cutbacks and commits leave no trace;
* the rate material (Abaqus' Jaumann-rate Hooke law) along that path agrees with the total Cauchy-log-strain law
  at these ~1 % strains to a few 1e-4, a gap that halves with the increments (their error, first order).
"""
from __future__ import annotations

import pytest

from analysis.contact.hertz import young_modulus
from fem import core, isotropic, load_path

pytestmark = pytest.mark.fem

RADIUS, SHEAR, NU = 1.0e-3, 29.0e9, 0.3
LEVELS = [1.0e6, 2.0e6, 4.0e6]
ELEMENTS, FAR = 2.0, 0.3  # coarse: the test is of the path, not of the mesh


def path_levels(material: str, substeps: int = 1) -> list[isotropic.LevelResult]:
    saved = core.MATERIAL
    core.MATERIAL = material
    try:
        return list(load_path.run_range(RADIUS, SHEAR, NU, LEVELS, ELEMENTS, FAR, substeps, log=lambda _: None))
    finally:
        core.MATERIAL = saved


def fresh_force(material: str, approach_m: float) -> float:
    saved = core.MATERIAL
    core.MATERIAL = material
    try:
        young = float(young_modulus(SHEAR, NU))
        spec = load_path.range_mesh_spec(RADIUS, young, NU, min(LEVELS), max(LEVELS), ELEMENTS, FAR)
        return isotropic.OctantModel(RADIUS, SHEAR, NU, spec).solve(approach_m, LEVELS[-1] * RADIUS ** 2).wall_force_n
    finally:
        core.MATERIAL = saved


@pytest.fixture(scope="module")
def paths(fem_cache):
    return {"total": path_levels("cauchy_log_strain"), "rate": path_levels("jaumann"),
            "rate_half_steps": path_levels("jaumann", substeps=2)}


def test_lead_in_climbs_geometrically_to_the_first_level():
    stresses = load_path.lead_in_stresses_pa(5.0e7)
    assert len(stresses) == load_path.LEAD_IN_STEPS
    assert stresses[0] == pytest.approx(load_path.LEAD_IN_START_FRACTION * 5.0e7)
    ratios = [b / a for a, b in zip(stresses, stresses[1:] + [5.0e7])]
    assert max(ratios) == pytest.approx(min(ratios), rel=1e-9)


def test_path_reaches_every_level(paths):
    for levels in paths.values():
        assert len(levels) == len(LEVELS)
        for level, target in zip(levels, LEVELS):
            assert level.effective_stress_pa / target == pytest.approx(1.0, abs=0.1)
            assert level.bulk_modulus_pa > 0


def test_total_material_forgets_its_path(paths):
    last = paths["total"][-1]
    assert last.wall_force_n == pytest.approx(fresh_force("cauchy_log_strain", last.wall_approach_m), rel=1e-6)


def test_rate_material_follows_the_total_law_at_small_strain(paths):
    """At the last level, the Jaumann path's force against the total law's at the same approach (a fresh solve):
    within 1e-3 at these ~1 % strains, and the gap is the increments' error, not the rate form's: halving every
    increment halves it (first order: material points entering contact within an increment see a kinked path;
    1, 2, 4, 8 increments a level gave 4.5, 2.2, 1.3, 0.8 e-4 with the lead-in unhalved, 2026-12-24)."""
    gaps = {}
    for name in ("rate", "rate_half_steps"):
        last = paths[name][-1]
        gaps[name] = last.wall_force_n / fresh_force("cauchy_log_strain", last.wall_approach_m) - 1.0
    assert abs(gaps["rate"]) < 1e-3
    assert 0.3 < gaps["rate_half_steps"] / gaps["rate"] < 0.7
