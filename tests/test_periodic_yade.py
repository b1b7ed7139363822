"""The periodic cell in YADE (packing.boundary = "periodic"): engine list, lattices against the bulk closed forms,
contacts across the cell boundary, and a random packing end to end through run_case.py.

Each run takes seconds (27-sphere simple cubic, 32-sphere fcc, 100-sphere random packing); outputs go to tmp_path.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from analysis import lattice, single_grain
from analysis.cases import load_case

pytestmark = pytest.mark.yade
SMOKE = Path(__file__).resolve().parents[1] / "cases" / "smoke"
CHECKS = Path(__file__).resolve().parent / "yade_checks"
RADIUS_M = 1e-3
PROBE = 1e-3  # the lattices' default probe_relative_size
LATTICE_ENGINES = ["ForceResetter", "InsertionSortCollider", "InteractionLoop", "PeriTriaxController",
                   "NewtonIntegrator"]

LATTICE_CASE = """[case]
name = "{name}"
[material]
poisson_ratio = 0.2
[packing]
kind = "{kind}"
lattice_cells = {cells}
boundary = "periodic"
unbalanced_force_tolerance = 1.0e-10
[law]
{law}
[loading]
probe_cross_check = true
[[loading.ranges]]
sigma_min_pa = 1.0e5
sigma_max_pa = 1.0e7
n_levels = 3
[numerics]
residual_tolerance = {tolerance}
"""


def lattice_case(tmp_path, kind: str, cells: int, law: str = 'base = "hertz"', tolerance: str = "1.0e-11") -> Path:
    path = tmp_path / f"{kind}_periodic.toml"
    path.write_text(LATTICE_CASE.format(name=f"{kind}_periodic", kind=kind, cells=cells, law=law, tolerance=tolerance))
    return path


def fabric_levels(tmp_path: Path, sidecar: dict) -> list[dict]:
    """The level details of a run made by the run_case fixture (tmp_path/results/<case>/<run>.fabric.json)."""
    path = tmp_path / "results" / sidecar["case_name"] / sidecar["fabric_file"]
    return json.loads(path.read_text())["levels"]


def only(runs: dict):
    (value,) = runs.values()
    return value


@pytest.mark.parametrize("kind, cells, grains, coordination", [("simple_cubic", 3, 27, 6.0), ("fcc", 2, 32, 12.0)])
def test_periodic_lattices_equal_the_bulk_closed_forms(run_case, tmp_path, kind, cells, grains, coordination):
    """Hertz SC and fcc in a periodic cell at 0.1, 1 and 10 MPa: K0 from the periodic stiffness matrix equals the
    tangent closed form (SC: the single grain's tangent K0, since delta_gg = 2 delta_w; fcc:
    lattice.fcc_bulk_tangent_modulus) and the probes' secant K0 the probe closed forms, both to 1e-6. No walls: the
    bulk value, not the walled lattice's (fcc m = 2 in six walls is 6 % stiffer than its walled closed form and
    below the bulk one)."""
    case_file = lattice_case(tmp_path, kind, cells)
    table, sidecar = only(run_case(case_file))
    law = load_case(case_file)[0].contact_law()
    stresses = table.sigma_target_pa.to_numpy()
    if kind == "simple_cubic":
        tangent = [single_grain.tangent_bulk_modulus(law, s, RADIUS_M) for s in stresses]
        secant = [single_grain.probe_bulk_modulus(law, s, RADIUS_M, PROBE) for s in stresses]
    else:
        tangent = [lattice.fcc_bulk_tangent_modulus(law, s, RADIUS_M) for s in stresses]
        secant = lattice.fcc_bulk_curve(law, stresses, RADIUS_M, PROBE)
    np.testing.assert_allclose(table.bulk_modulus_pa, tangent, rtol=1e-6)
    np.testing.assert_allclose(table.probe_bulk_modulus_pa, secant, rtol=1e-6)
    np.testing.assert_allclose(table.effective_stress_pa, stresses, rtol=1e-10)
    assert (table.coordination_number == coordination).all() and (table.rattler_fraction == 0).all()
    assert (table.wall_contact_fraction == 0).all() and table.wall_force_n.isna().all()
    # the package's Love-Weber sum with the image shift is YADE's cell stress (utils.getStress)
    assert (np.abs(table.love_weber_rel_diff) < 1e-12).all()
    assert sidecar["engines"] == LATTICE_ENGINES
    assert sidecar["packing"] == f"{kind}_{'k' if kind == 'simple_cubic' else 'm'}{cells}_N{grains}_periodic"
    levels = fabric_levels(tmp_path, sidecar)
    # the lattice straddles the cell boundary: SC k = 3 has one crossing contact per chain (9 chains x 3 axes)
    crossing = [level["contacts_across_cell_boundary"] for level in levels]
    assert crossing == ([27] * 3 if kind == "simple_cubic" else [84] * 3)
    assert all(level["cell_shear_stress_ratio"] < 1e-10 for level in levels)


@pytest.mark.parametrize("kind, cells, top_pa", [("fcc", 2, "1.0e7"), ("simple_cubic", 3, "1.0e6")])
def test_periodic_lattices_with_lateral_extension_equal_their_closed_forms(run_case, tmp_path, kind, cells, top_pa):
    """Tatara + lateral extension (each grain's extension moves its other contacts): K0 of the periodic stiffness
    matrix equals the exact tangent to 5e-6 (measured ~1e-11), fcc at 0.1-10 MPa, simple cubic at 0.1-1 MPa (above
    that the unstable periodic SC lattice buckles once the coupled law updates break its symmetry; with the probes'
    extra equilibria, already at 1 MPa)."""
    case_file = lattice_case(tmp_path, kind, cells, 'base = "tatara"\nlateral_extension = true', "1.0e-10")
    text = case_file.read_text().replace("sigma_max_pa = 1.0e7", f"sigma_max_pa = {top_pa}")
    if kind == "simple_cubic":  # the probes' extra equilibria give the instability the time to grow: matrix only
        text = text.replace("probe_cross_check = true", "probe_cross_check = false")
    case_file.write_text(text)
    table, _ = only(run_case(case_file))
    law = load_case(case_file)[0].contact_law()
    stresses = table.effective_stress_pa.to_numpy()
    closed = (lattice.fcc_bulk_tangent_modulus if kind == "fcc" else single_grain.tangent_bulk_modulus)
    np.testing.assert_allclose(table.bulk_modulus_pa, [closed(law, s, RADIUS_M) for s in stresses], rtol=5e-6)
    assert stresses.max() > 0.99 * float(top_pa)


def test_contacts_across_the_cell_boundary_get_their_image_normal_and_the_law_force(run_yade, tmp_path):
    """fcc m = 2 with Tatara and lateral extension (the adapter imposes the coupled law on every contact, the
    offsets built from the contact normals): at 1 MPa the 84 contacts whose cellDist is not zero have the branch
    x2 + H cellDist - x1 (length 2R - delta, not the cell-spanning x2 - x1), YADE's own normal, and the law's force
    as closely as the inner contacts."""
    case_file = lattice_case(tmp_path, "fcc", 2, 'base = "tatara"\nlateral_extension = true', "1.0e-10")
    out = tmp_path / "normals.json"
    run_yade(CHECKS / "periodic_normals.py", case_file, out)
    result = json.loads(out.read_text())
    assert result["contacts"] == 192 and result["crossing"] == 84
    assert result["shifted_length_max_m"] < 2.0 * RADIUS_M
    assert result["unshifted_length_min_m"] > 0.75 * result["cell_side_m"]
    assert result["normal_angle_max"] < 1e-10
    assert result["crossing_force_mismatch_max"] < 1e-9 and result["inner_force_mismatch_max"] < 1e-9


@pytest.mark.parametrize("kind, cells, stable", [("simple_cubic", 3, False), ("fcc", 2, True)])
def test_stable_state_tells_an_unstable_lattice_from_a_stable_one(run_yade, tmp_path, kind, cells, stable):
    """cell.stable_state, the acceptance that makes a random packing settle until stable: the pressed periodic
    simple cubic lattice is an unstable equilibrium (C44 = -sigma' exactly, the kernel's closed form), FCC a stable
    one (C44 > 0)."""
    out = tmp_path / "stability.json"
    run_yade(CHECKS / "periodic_stability.py", lattice_case(tmp_path, kind, cells), out)
    result = json.loads(out.read_text())
    assert result["stable"] is stable and result["indefinite"] is not stable
    if kind == "simple_cubic":
        assert result["c44_over_stress"] == pytest.approx(-1.0, abs=1e-6)
    else:
        assert result["c44_over_stress"] > 1.0


def test_random_packing_in_a_periodic_cell_runs_end_to_end(run_case, tmp_path):
    """The periodic smoke case through run_case.py: radius growth in the fixed cell, then the cell controller holds
    sigma' I (normal and shear stresses) at every level to the walls' acceptance residuals."""
    table, sidecar = only(run_case(SMOKE / "packing_random_periodic_smoke.toml"))
    assert sidecar["engines"] == ["ForceResetter", "InsertionSortCollider", "InteractionLoop",
                                  "GlobalStiffnessTimeStepper", "PeriTriaxController", "NewtonIntegrator"]
    assert sidecar["packing"] == "random_mono_N100_periodic" and sidecar["packing_family"] == "random_mono_periodic"
    assert sidecar["packing_preparation"]["compaction"] == "growth"
    # frictionless spheres compressed from a gas jam near a solid fraction of 0.64 (n ~ 0.36) with Z ~ 6
    assert (table.porosity > 0.33).all() and (table.porosity < 0.40).all()
    assert (table.coordination_number > 5.8).all() and (table.coordination_number < 7.5).all()
    assert (table.wall_contact_fraction == 0).all()
    assert (table.stress_residual < 1e-4).all() and (table.unbalanced_force < 1e-3).all()
    assert (np.abs(table.love_weber_rel_diff) < 1e-12).all()
    assert np.all(np.diff(table.bulk_modulus_pa) > 0) and (table.linear_shear_modulus_pa > 0).all()
    ratio = table.bulk_modulus_pa / table.emt_bulk_modulus_pa
    assert (ratio > 0.2).all() and (ratio < 1.5).all()
    levels = fabric_levels(tmp_path, sidecar)
    assert all(level["cell_shear_stress_ratio"] < 1e-4 for level in levels)  # the shear servo holds sigma_ij = 0
    assert all(level["contacts_across_cell_boundary"] > 0 for level in levels)


def test_rough_contacts_in_a_periodic_cell_settle_with_the_adapted_shear_gain(run_case, tmp_path):
    """The rough law's steep light-load branch makes the packing stiff in shear against its contact strain scale: the
    fixed gain 6 held |sigma_ij| at +-1.5e-2 sigma' at 1 MPa, alternating in sign at every check, past the case's
    200 000-step limit (the run then fails); the adapted gain (analysis.servo_gain) settles each level."""
    table, sidecar = only(run_case(SMOKE / "packing_random_periodic_rough_smoke.toml"))
    assert sidecar["packing"] == "random_mono_N300_periodic" and len(table) == 3
    assert (table.stress_residual < 1e-4).all() and (table.unbalanced_force < 1e-3).all()
    levels = fabric_levels(tmp_path, sidecar)
    assert all(level["cell_shear_stress_ratio"] < 1e-4 for level in levels)
    # the rough law is softer than Hertz at light load and stiffens faster: K0 rises by more than 10^(1/3) a decade
    assert table.bulk_modulus_pa.iloc[-1] / table.bulk_modulus_pa.iloc[0] > 10 ** 0.4


def test_frictional_random_packing_in_a_periodic_cell_holds_its_stress_and_has_a_bulk_g0(run_case, tmp_path):
    """Friction makes the packing as stiff in shear as a lattice: the shear servo's frictional gain holds sigma_ij = 0
    within a few hundred steps a level (gain 6, the frictionless one, kept |sigma_xy| ~ 0.3 sigma' for 500 k steps),
    and G0 lies below the affine (effective-medium) Hertz-Mindlin bound, which relaxation can only lower, and well
    above the frictionless packing's (G0 / K0 ~ 0.02-0.1 near jamming)."""
    table, sidecar = only(run_case(SMOKE / "packing_random_periodic_frictional_smoke.toml"))
    assert sidecar["packing"] == "random_mono_N100_f30_periodic"
    assert (table.stress_residual < 1e-4).all() and (table.unbalanced_force < 1e-3).all()
    assert (table.steps < 20_000).all()
    levels = fabric_levels(tmp_path, sidecar)
    assert all(level["cell_shear_stress_ratio"] < 1e-3 for level in levels)
    shear, bulk = table.linear_shear_modulus_pa, table.bulk_modulus_pa
    assert (shear < table.emt_shear_modulus_pa).all() and (shear / bulk > 0.3).all()
    assert np.all(np.diff(shear) > 0)


def test_enthalpy_minima_in_a_periodic_cell_need_no_creep(run_case, tmp_path):
    """packing.compaction and numerics.level_approach = "enthalpy_minimisation": the gas and every next level are
    put at the Hertz enthalpy's minimum (analysis.enthalpy_minimisation), with no extra engine. A minimum carries
    sigma' I and is stable, so the controller accepts each level at its first check (one check interval, 50 steps:
    the growth-prepared smoke case needs 10^3-10^4 a level) and the stiffness matrix needs no settling; the packing
    is a jammed frictionless one (solid fraction near 0.64, Z over the non-rattlers above the isostatic 6)."""
    table, sidecar = only(run_case(SMOKE / "packing_random_periodic_minimised_smoke.toml"))
    assert sidecar["engines"] == ["ForceResetter", "InsertionSortCollider", "InteractionLoop",
                                  "GlobalStiffnessTimeStepper", "PeriTriaxController", "NewtonIntegrator"]
    preparation = sidecar["packing_preparation"]
    assert preparation["compaction"] == "enthalpy_minimisation" and preparation["compaction_steps"] == 0
    assert preparation["minimisation_force_residual"] < 1e-4
    assert (table.steps <= 50).all()
    assert (table.stress_residual < 1e-4).all() and (table.unbalanced_force < 1e-3).all()
    assert (table.porosity > 0.34).all() and (table.porosity < 0.39).all()
    assert (table.coordination_number > 6.0).all()
    assert np.all(np.diff(table.bulk_modulus_pa) > 0) and (table.linear_shear_modulus_pa > 0).all()
    levels = fabric_levels(tmp_path, sidecar)
    assert all(level["cell_shear_stress_ratio"] < 1e-4 for level in levels)
