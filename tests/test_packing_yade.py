"""Assemblies in YADE: lattices against closed forms, a small random packing, engine lists, file contract.

Each run is a few seconds (2^3 SC, 63-sphere FCC, 100-sphere random packing); everything is written to tmp_path.
"""
import json
from pathlib import Path

import numpy as np
import pandas
import pytest

from analysis import lattice, single_grain, vtk_files
from analysis.contact import law as contact_law
from analysis.cases import load_case
from analysis.fitting import fit_power_law
from analysis.packing_figures import force_chain_figure
from analysis.write_roots import allow_root

pytestmark = pytest.mark.yade
SMOKE = Path(__file__).resolve().parents[1] / "cases" / "smoke"

LAWS = {
    "hertz": 'base = "hertz"',
    "tatara+lateral_extension": 'base = "tatara"\nlateral_extension = true',
    "hertz+rough_power": 'base = "hertz"\nroughness = "rough_power"',
}


def sc_case(tmp_path, law_key: str, cells: int = 2) -> Path:
    text = (SMOKE / "packing_sc_smoke.toml").read_text()
    text = text.replace('base = "hertz"', LAWS[law_key]).replace("lattice_cells = 2", f"lattice_cells = {cells}")
    # custom laws: residuals at 1e-10 (the law residual is re-imposed every check)
    if law_key != "hertz":
        text = text.replace("1.0e-11", "1.0e-10")
    path = tmp_path / f"sc_{law_key.replace('+', '_')}.toml"
    path.write_text(text)
    return path


def only(runs: dict):
    (value,) = runs.values()
    return value


@pytest.mark.parametrize("law_key", list(LAWS))
def test_simple_cubic_equals_its_closed_form_and_the_single_grain(run_case, tmp_path, law_key):
    case_file = sc_case(tmp_path, law_key)
    table, sidecar = only(run_case(case_file))
    run = load_case(case_file)[0]
    law = run.contact_law()
    stresses = table.sigma_target_pa.to_numpy()
    closed = lattice.simple_cubic_curve(law, stresses, 1e-3, 2, 1e-3)
    np.testing.assert_allclose(table.bulk_modulus_pa, closed, rtol=2e-6)
    grain = single_grain.reference_curve(law, stresses, 1e-3, 1e-3)["bulk_modulus_pa"]
    n_dem = fit_power_law(table.effective_stress_pa, table.bulk_modulus_pa).exponent
    n_grain = fit_power_law(stresses, grain).exponent
    if law.label in ("hertz", "tatara+lateral_extension"):
        # symmetric laws: the lattice is a repeated single grain
        np.testing.assert_allclose(table.bulk_modulus_pa, grain, rtol=2e-6)
        assert abs(n_dem - n_grain) < 1e-6
    else:
        # a rough grain-grain contact is not twice a rough-on-smooth-wall contact
        assert np.max(np.abs(table.bulk_modulus_pa / grain - 1)) > 1e-3
    # the SC wall overlap is the single grain's approach
    approach = single_grain.reference_curve(law, stresses, 1e-3, 1e-3)["wall_approach_m"]
    if law.label == "hertz":
        np.testing.assert_allclose(table.wall_approach_m, approach, rtol=1e-6)
    assert (table.coordination_number == 6.0).all() and (table.rattler_fraction == 0).all()
    np.testing.assert_allclose(table.wall_contact_fraction, 24 / 36, rtol=1e-12)
    assert (table.unbalanced_force < 1e-9).all() and (np.abs(table.love_weber_rel_diff) < 1e-8).all()
    # a lattice needs no contact detection after set-up, and no friction, rotations or gravity
    engines = sidecar["engines"]
    assert "InsertionSortCollider" not in engines and "GlobalStiffnessTimeStepper" not in engines
    assert engines[:2] == ["ForceResetter", "InteractionLoop"] and engines[-2:] == ["TriaxialStressController",
                                                                                  "NewtonIntegrator"]
    assert sidecar["packing"] == "simple_cubic_k2_N8" and sidecar["n_grains"] == 8


@pytest.mark.parametrize("law_key", ["hertz", "hertz+rough_power"])
def test_fcc_against_its_closed_forms(run_case, tmp_path, law_key):
    """FCC against its walled and bulk closed forms, for Hertz and for the rough law (which stalled past
    7.5 MPa in the secant form and converges with the two-constant one)."""
    case_file = SMOKE / "packing_fcc_smoke.toml"
    if law_key != "hertz":
        case_file = tmp_path / "fcc_rough.toml"
        case_file.write_text((SMOKE / "packing_fcc_smoke.toml").read_text().replace('base = "hertz"', LAWS[law_key])
                             .replace("unbalanced_force_tolerance = 1.0e-11", "unbalanced_force_tolerance = 1.0e-6")
                             .replace("residual_tolerance = 1.0e-11", "residual_tolerance = 1.0e-8"))
    table, sidecar = only(run_case(case_file))
    run = load_case(case_file)[0]
    law = run.contact_law()
    stresses = table.sigma_target_pa.to_numpy()
    walled = lattice.fcc_walled_curve(law, stresses, 1e-3, 2, 1e-3)
    bulk = lattice.fcc_bulk_curve(law, stresses, 1e-3, 1e-3)
    ratio = table.bulk_modulus_pa.to_numpy() / walled
    # the edge and corner spheres (3 and 2 inward bonds instead of 4) relax non-affinely: +6 % for m = 2 with
    # Hertz; the rough law's steeper light-load branch relaxes less (+4.5 %) and joins Hertz's +6 % at high
    # stress, where it is an offset Hertz law
    assert np.all((ratio > 1.0) & (ratio < 1.10))
    assert np.ptp(ratio) < 0.01 if law_key == "hertz" else abs(ratio[-1] - 1.06) < 0.005
    assert np.all(table.bulk_modulus_pa.to_numpy() < bulk)  # the wall layers soften a small lattice
    n_dem = fit_power_law(table.effective_stress_pa, table.bulk_modulus_pa).exponent
    n_walled = fit_power_law(stresses, walled).exponent
    # the drift of DEM/walled along the curve bounds how far the exponents can differ
    drift = abs(np.log(ratio[-1] / ratio[0])) / np.log(stresses[-1] / stresses[0])
    assert abs(n_dem - n_walled) < drift + 3e-3
    if law_key == "hertz":
        assert abs(n_dem - fit_power_law(stresses, bulk).exponent) < 3e-3
    else:  # and roughness raises n well above the same lattice's Hertz exponent
        hertz = contact_law.make_law({"base": "hertz"}, law.young_pa, law.poisson)
        assert n_dem > fit_power_law(stresses, lattice.fcc_walled_curve(hertz, stresses, 1e-3, 2, 1e-3)).exponent + 0.05
    assert (table.n_grains == 63).all() and (table.rattler_fraction == 0).all()
    assert "InsertionSortCollider" not in sidecar["engines"]


def test_small_random_packing(run_case):
    runs = run_case(SMOKE / "packing_random_smoke.toml")
    table, sidecar = only(runs)
    engines = sidecar["engines"]
    assert engines == ["ForceResetter", "InsertionSortCollider", "InteractionLoop", "GlobalStiffnessTimeStepper",
                       "TriaxialStressController", "NewtonIntegrator"]
    assert sidecar["packing"] == "random_mono_N100"
    assert (table.porosity > 0.35).all() and (table.porosity < 0.55).all()
    assert (table.coordination_number > 4.0).all() and (table.coordination_number < 7.0).all()
    assert (table.rattler_fraction < 0.25).all()
    assert (table.unbalanced_force < 1e-3).all() and (table.stress_residual < 1e-4).all()
    assert (np.abs(table.love_weber_rel_diff) < 2e-3).all()
    ratio = table.bulk_modulus_pa / table.emt_bulk_modulus_pa
    assert (ratio > 0.2).all() and (ratio < 1.5).all()
    assert np.all(np.diff(table.bulk_modulus_pa) > 0)
    from analysis import records
    from analysis.packing import PACKING_COLUMNS

    # file contract: LEVEL_COLUMNS unchanged and first, the packing columns after them
    assert list(table.columns) == list(records.LEVEL_COLUMNS) + list(PACKING_COLUMNS)
    assert sidecar["fabric_file"] == "packing_random_smoke.fabric.json"
    assert sidecar["packing_preparation"]["compaction"] == "growth"


def test_frictional_packing_gives_g0(run_case):
    table, sidecar = only(run_case(SMOKE / "packing_g0_smoke.toml"))
    assert sidecar["packing"] == "random_mono_N100_f30"
    assert (table.shear_modulus_pa > 0).all() and np.all(np.diff(table.shear_modulus_pa) > 0)
    ratio = table.shear_modulus_pa / table.bulk_modulus_pa
    assert (ratio > 0.3).all() and (ratio < 1.5).all()
    # affine theory is an upper bound for the shear modulus of a disordered packing
    assert (table.shear_modulus_pa < table.emt_shear_modulus_pa).all()
    m = fit_power_law(table.effective_stress_pa, table.shear_modulus_pa).exponent
    assert 0.25 < m < 0.6
    assert (table.shear_probe_strain == 1e-5).all()



def test_frictional_graded_packing_from_10_kpa_in_walls(run_case):
    """At 10 kPa the goal's pair overlap is 1.1e-4 R: the walls' radius growth must stop at a packing (not at a gas
    whose impacts carry the goal's stress for an instant) with a final rate under that scale, and the small grains
    that end in floppy modes are left out of the stiffness matrix as rattlers, so every level has K0 and G0."""
    table, sidecar = only(run_case(SMOKE / "packing_random_graded_frictional_low_stress_smoke.toml"))
    preparation = sidecar["packing_preparation"]
    assert preparation["porosity_after_compaction"] < 0.5  # a graded packing, not the gas (0.67 without the test)
    assert (table.coordination_number > 4.0).all() and (table.porosity < 0.5).all()
    assert np.isfinite(table.bulk_modulus_pa).all() and np.isfinite(table.shear_modulus_pa).all()
    assert np.all(np.diff(table.shear_modulus_pa) > 0) and (table.shear_modulus_pa < table.emt_shear_modulus_pa).all()
    m = fit_power_law(table.effective_stress_pa, table.shear_modulus_pa).exponent
    assert 0.25 < m < 0.6


def test_a_packing_run_says_what_it_does(run_yade, tmp_path):
    """Progress a user can follow: the packing being built, every level with the time left, and the fitted exponents
    with their 95 % intervals when the run ends (the same numbers as a fit of the written table)."""
    results = tmp_path / "results"
    case = SMOKE / "packing_random_graded_frictional_low_stress_smoke.toml"
    output = run_yade(Path(__file__).resolve().parents[1] / "yade_scripts" / "run_case.py", case,
                      "--results-dir", results).stdout
    lines = [line for line in output.splitlines() if line.startswith("[run 1/1]")]
    assert "building random_graded_N150_f30" in lines[0]
    assert [line.split(": ", 1)[1].split(" sigma")[0] for line in lines if ": level " in line] == \
        ["level 1/3", "level 2/3", "level 3/3"]
    assert all("s left" in line for line in lines if ": level " in line)
    (table_path,) = results.glob("*/*.csv")
    table = pandas.read_csv(table_path)
    fit = fit_power_law(table.effective_stress_pa, table.bulk_modulus_pa)
    half = (fit.exponent_ci95_high - fit.exponent_ci95_low) / 2
    assert any(f"n (K0) = {fit.exponent:.4f} +- {half:.4f} (95 %)" in line for line in lines)
    assert any(line.split(": ", 1)[1].startswith("m (G0) = ") for line in lines)

REPRODUCIBILITY_SCRIPT = '''
import json
from types import SimpleNamespace
from yade_scripts import grains
table = SimpleNamespace(kind="random", radius_m=1e-3, n_grains=300, seed=7, initial_solid_fraction=0.25,
                        size_distribution=None, radius_spread=0.2)
out = {{}}
for distribution in ("mono", "uniform", "graded"):
    table.size_distribution = distribution
    first, second = grains.random_grains(table), grains.random_grains(table)
    table.seed = 8
    other = grains.random_grains(table)
    table.seed = 7
    out[distribution] = {{"same": bool((first.centres_m == second.centres_m).all() and (first.radii_m == second.radii_m).all()),
                         "differs": bool((first.centres_m != other.centres_m).any()),
                         "count": len(first.radii_m), "mean_radius": float(first.radii_m.mean()),
                         "min_ratio": float(first.radii_m.min() / first.radii_m.mean()),
                         "max_ratio": float(first.radii_m.max() / first.radii_m.mean())}}
open({out!r}, "w").write(json.dumps(out))
import os; os._exit(0)
'''


def test_random_packings_are_seeded_and_reproducible(run_yade, tmp_path):
    script = tmp_path / "reproducible.py"
    out = tmp_path / "out.json"
    script.write_text(REPRODUCIBILITY_SCRIPT.format(root=str(Path(__file__).resolve().parents[1]), out=str(out)))
    run_yade(script)
    result = json.loads(out.read_text())
    for distribution, values in result.items():
        assert values["same"] and values["differs"] and values["count"] == 300, distribution
    assert result["mono"]["min_ratio"] == pytest.approx(1.0) and result["mono"]["max_ratio"] == pytest.approx(1.0)
    # uniform within +-20 %: makeCloud's deterministic sizes span R(1 - 0.2) .. R(1 + 0.2)
    assert 0.79 < result["uniform"]["min_ratio"] < 0.82 and 1.18 < result["uniform"]["max_ratio"] < 1.21
    # graded: the sand-like mass grading scaled to the mean radius R
    assert result["graded"]["mean_radius"] == pytest.approx(1e-3, rel=1e-9)
    assert result["graded"]["min_ratio"] < 0.75 and result["graded"]["max_ratio"] > 1.25


def _timestep_bound(table, sidecar, law, radius_m: float) -> np.ndarray:
    """sqrt(2) x 0.8 x sqrt(m / k): GlobalStiffnessTimeStepper's step for the lightest grain held by a single
    contact of the largest force (a grain's stiffness is at least that of its stiffest contact) [s]."""
    density = sidecar["case"]["material"]["density_kg_m3"]
    mass = density * 4.0 / 3.0 * np.pi * radius_m ** 3
    force = table.max_contact_force_ratio * table.mean_contact_force_n
    stiffness = law.normal_stiffness(law.overlap_from_force(force, radius_m, radius_m), radius_m, radius_m)
    return np.sqrt(2.0) * 0.8 * np.sqrt(mass / stiffness)


def test_time_step_follows_the_contact_stiffness_and_the_smallest_grains(run_case, tmp_path):
    """Hertz: k ~ F^(1/3), so the stable step falls like sigma'^(-1/6) as the packing stiffens; a wide size
    distribution (radii 0.4 R .. 1.6 R, a size ratio of 4) is held to the step of its lightest grains."""
    mono_table, mono_sidecar = only(run_case(SMOKE / "packing_random_smoke.toml"))
    text = (SMOKE / "packing_random_smoke.toml").read_text().replace(
        'size_distribution = "mono"', 'size_distribution = "uniform"\nradius_spread = 0.6')
    wide_case = tmp_path / "packing_random_wide.toml"
    wide_case.write_text(text)
    wide_table, wide_sidecar = only(run_case(wide_case))
    law = load_case(wide_case)[0].contact_law()
    slope = np.polyfit(np.log(mono_table.effective_stress_pa), np.log(mono_table.timestep_s), 1)[0]
    assert abs(slope - (-1.0 / 6.0)) < 0.04
    # never above the stability limit of the stiffest contact on the lightest grain
    assert (mono_table.timestep_s <= _timestep_bound(mono_table, mono_sidecar, law, 1e-3)).all()
    assert (wide_table.timestep_s <= _timestep_bound(wide_table, wide_sidecar, law, 0.4e-3)).all()
    assert (wide_table.timestep_s < 0.7 * mono_table.timestep_s).all()
    # the wide packing is as well converged and as consistent as the monodisperse one
    assert (wide_table.unbalanced_force < 1e-3).all() and (wide_table.stress_residual < 1e-4).all()
    assert (np.abs(wide_table.love_weber_rel_diff) < 2e-3).all()
    assert np.all(np.isfinite(wide_table.bulk_modulus_pa)) and np.all(np.diff(wide_table.bulk_modulus_pa) > 0)


def test_laws_start_from_the_same_hertz_prepared_packing(run_case, tmp_path):
    """packing.preparation_law = 'hertz': a custom-law run compacts the gas exactly as the Hertz run of the
    same seed (same steps, same porosity), so differences in n between the laws are paired."""
    base = (SMOKE / "packing_random_smoke.toml").read_text()
    poisson_case = tmp_path / "packing_random_poisson.toml"
    poisson_case.write_text(base.replace('base = "hertz"', LAWS["tatara+lateral_extension"])
                            .replace("unbalanced_force_tolerance = 1.0e-3", "unbalanced_force_tolerance = 3.0e-3")
                            .replace("law_residual_tolerance = 1.0e-4", "law_residual_tolerance = 1.0e-2"))
    hertz_table, hertz_sidecar = only(run_case(SMOKE / "packing_random_smoke.toml"))
    poisson_table, poisson_sidecar = only(run_case(poisson_case))
    hertz_prep, poisson_prep = hertz_sidecar["packing_preparation"], poisson_sidecar["packing_preparation"]
    assert poisson_prep["growth_steps"] == hertz_prep["growth_steps"] > 0
    assert poisson_prep["porosity_after_compaction"] == hertz_prep["porosity_after_compaction"]
    assert poisson_sidecar["law"] == "tatara+lateral_extension"
    # and the coupled law converged at every level, its force-weighted residual within the tolerance
    assert (poisson_table.law_residual < 1e-2).all() and (poisson_table.stress_residual < 1e-4).all()
    # the lateral extension stiffens the packing at every level where both have a K0, as it stiffens one grain (a
    # state the per-wall servos cannot hold has none: level 0 of the Poisson run on Debian's current YADE build)
    poisson_k, hertz_k = poisson_table.bulk_modulus_pa.to_numpy(), hertz_table.bulk_modulus_pa.to_numpy()
    both = np.isfinite(poisson_k) & np.isfinite(hertz_k)
    assert both.sum() >= 2 and (poisson_k[both] > hertz_k[both]).all()


def test_a_replica_is_its_seed_moved_by_a_hundredth_of_an_overlap(run_case, tmp_path):
    """packing.replica = 1: the seed's prepared packing (same growth, same porosity) with its centres moved by 1e-2
    of the Hertz pair overlap at the preparation stress (analysis.replicas) before the first level; it converges
    like its seed and its K0 stays within 1 % of the seed's (one contact network, another path)."""
    base = (SMOKE / "packing_random_smoke.toml").read_text()
    replica_case = tmp_path / "packing_random_replica.toml"
    replica_case.write_text(base.replace('name = "packing_random_smoke"', 'name = "packing_random_replica"')
                            .replace("seed = 1\n", "seed = 1\nreplica = 1\n"))
    seed_table, seed_sidecar = only(run_case(SMOKE / "packing_random_smoke.toml"))
    replica_table, replica_sidecar = run_case(replica_case)["packing_random_replica"]
    seed_prep, replica_prep = seed_sidecar["packing_preparation"], replica_sidecar["packing_preparation"]
    assert replica_prep["growth_steps"] == seed_prep["growth_steps"] > 0
    assert replica_prep["porosity_after_compaction"] == seed_prep["porosity_after_compaction"]
    assert "replica_displacement_m" not in seed_prep
    law = contact_law.make_law({"base": "hertz"}, 2.0 * 29e9 * 1.2, 0.2)
    overlap = float(law.overlap_from_force(1e5 * (2e-3) ** 2, 1e-3, 1e-3))
    # the sample standard deviation of 300 normal deviates: within 15 % (four of its own standard errors)
    assert replica_prep["replica_displacement_m"] == pytest.approx(1e-2 * overlap, rel=0.15)
    assert (replica_table.stress_residual < 1e-4).all() and (replica_table.unbalanced_force < 1e-3).all()
    # where both have a K0 (a walled state the per-wall servos cannot hold has none)
    replica_k, seed_k = replica_table.bulk_modulus_pa.to_numpy(), seed_table.bulk_modulus_pa.to_numpy()
    both = np.isfinite(replica_k) & np.isfinite(seed_k)
    assert both.sum() >= 2
    np.testing.assert_allclose(replica_k[both], seed_k[both], rtol=1e-2)


def test_vtk_files_of_a_level_read_back_with_every_grain_and_the_contact_forces(run_case, tmp_path):
    """outputs.vtk_levels = "first_last": YADE's VTKRecorder writes the first and last level of the range (spheres
    and interactions as a multiblock set, the walls as boxes); read back (analysis.vtk_files), every grain is
    there with its radius, every loaded grain-grain contact is a line with a positive normal force, and the
    forces' mean is the recorded mean contact force. The report draws the force chains from those files."""
    base = (SMOKE / "packing_random_smoke.toml").read_text()
    case = tmp_path / "packing_random_vtk.toml"
    case.write_text(base.replace('name = "packing_random_smoke"', 'name = "packing_random_vtk"')
                    + '\n[outputs]\nvtk_levels = "first_last"\n')
    table, sidecar = run_case(case)["packing_random_vtk"]
    assert sidecar["engines"] == ["ForceResetter", "InsertionSortCollider", "InteractionLoop",
                                  "GlobalStiffnessTimeStepper", "TriaxialStressController", "NewtonIntegrator"]
    levels = json.loads((tmp_path / "results" / "packing_random_vtk" / sidecar["fabric_file"]).read_text())["levels"]
    written = [level for level in levels if "vtk_files" in level]
    assert [level["level_index"] for level in written] == [0, 2]
    folder = tmp_path / "results" / "packing_random_vtk" / "packing_random_vtk.vtk"
    for level in written:
        assert (folder / level["vtk_files"]["walls"]).exists()
        state = vtk_files.read_level_state(folder / level["vtk_files"]["multiblock"])
        assert len(state.radii_m) == 100 and np.allclose(state.radii_m, 1e-3, rtol=1e-6)
        loaded = state.normal_force_n[state.normal_force_n > 0]
        grain_contacts = level["n_contacts"] * (1.0 - level["wall_contact_fraction"])
        assert abs(len(loaded) - grain_contacts) <= 0.02 * grain_contacts + 1
        np.testing.assert_allclose(state.contact_ends_m.shape, (len(state.normal_force_n), 2, 3))
        # the lines join grain centres: each end is within float32 rounding of a sphere's centre
        distance = np.linalg.norm(state.contact_ends_m[:, 0, None, :] - state.centres_m[None], axis=2).min(axis=1)
        assert distance.max() < 1e-8
    high = vtk_files.read_level_state(folder / written[-1]["vtk_files"]["multiblock"])
    low = vtk_files.read_level_state(folder / written[0]["vtk_files"]["multiblock"])
    assert high.normal_force_n.mean() > 10 * low.normal_force_n.mean()  # 100x the stress: forces grow with it
    allow_root(tmp_path / "report")
    (tmp_path / "report").mkdir()
    sidecar["_csv_path"] = str(tmp_path / "results" / "packing_random_vtk" / "packing_random_vtk.csv")
    assert force_chain_figure([(table, sidecar)], tmp_path / "report").exists()


def test_probes_are_repeated_when_the_packing_rearranges(run_yade, tmp_path):
    """loading.probe_level on an elastic box with K0 = K_c sigma'^n (closed form) whose upper probe collapses
    once: the level is probed again and the recorded K0 is the elastic one; the two halves of an elastic probe
    differ by n Delta only."""
    out = tmp_path / "probe_repeat.json"
    run_yade(Path(__file__).parent / "yade_checks" / "probe_repeat.py", out)
    checks = json.loads(out.read_text())
    true_modulus = checks["true_modulus_pa"]
    np.testing.assert_allclose(checks["elastic"]["mismatch"], 0.4 * 1e-2, rtol=1e-3)
    assert checks["elastic"]["repeats"] == 0
    np.testing.assert_allclose(checks["elastic"]["bulk_modulus_pa"], true_modulus, rtol=1e-9)
    once = checks["one_collapse"]
    assert once["repeats"] == 1 and once["elastic"] and once["steps"] == 6 * 100
    np.testing.assert_allclose(once["bulk_modulus_pa"], true_modulus, rtol=1e-9)
    # without the check the collapse is recorded as K0 (a third too soft here)
    assert checks["no_check"]["repeats"] == 0 and checks["no_check"]["bulk_modulus_pa"] < 0.8 * true_modulus
    # a packing that keeps collapsing is recorded after the last repeat, flagged as not elastic
    persistent = checks["keeps_collapsing"]
    assert persistent["repeats"] == checks["max_repeats"] and not persistent["elastic"]


def test_rough_law_in_a_random_packing_obeys_the_law_at_light_damping(run_case, tmp_path):
    """Hertz + rough_power on the 100-sphere packing at the default damping (0.2) and the study's law tolerance
    (1e-4, force-weighted): the two-constant contact form (force and tangent of the law at every update) keeps
    every recorded equilibrium on the law; roughness softens the packing at light load and raises n."""
    rough_case = tmp_path / "packing_random_rough.toml"
    rough_case.write_text((SMOKE / "packing_random_smoke.toml").read_text()
                          .replace('base = "hertz"', LAWS["hertz+rough_power"]))
    hertz_table, _ = only(run_case(SMOKE / "packing_random_smoke.toml"))
    rough_table, rough_sidecar = only(run_case(rough_case))
    assert rough_sidecar["case"]["numerics"]["damping"] == 0.2  # the assemblies' default
    assert rough_sidecar["engines"] == ["ForceResetter", "InsertionSortCollider", "InteractionLoop",
                                        "GlobalStiffnessTimeStepper", "TriaxialStressController", "NewtonIntegrator"]
    assert (rough_table.law_residual < 1e-4).all() and (rough_table.stress_residual < 1e-4).all()
    assert (rough_table.probe_repeats <= 2).all()
    hertz_k0, rough_k0 = hertz_table.bulk_modulus_pa.to_numpy(), rough_table.bulk_modulus_pa.to_numpy()
    assert rough_k0[0] < 0.75 * hertz_k0[0]  # 0.1 MPa: below the GJM transition, softer than Hertz
    np.testing.assert_allclose(rough_k0[-1], hertz_k0[-1], rtol=0.25)  # 10 MPa: mostly past it
    stress = hertz_table.effective_stress_pa.to_numpy()
    assert fit_power_law(stress, rough_k0).exponent > fit_power_law(stress, hertz_k0).exponent + 0.05


@pytest.mark.parametrize("tangent, period", [("pair", 1), ("proportional_loading", 1), ("pair", 10)])
def test_lateral_coupling_uses_the_contact_geometry_and_reaches_its_fixed_point(run_yade, tmp_path, tangent, period):
    """The adapter takes contact normals from the body positions (not a Vector3 read per interaction): they
    equal YADE's ScGeom normals up to one step's motion, so the lateral-extension offsets do too; and after an
    update the forces YADE carries (kno u^1.5 - adhesionForce) are the coupled law's fixed point
    F = F_law(u + L(F)), evaluated independently from analysis.contact with the ScGeom normals. The light-contact
    hook's PyRunner runs every numerics.light_contact_period steps (its iterPeriod is the knob)."""
    case = tmp_path / "random_lateral.toml"
    case.write_text((SMOKE / "packing_random_smoke.toml").read_text()
                    .replace('base = "hertz"', LAWS["tatara+lateral_extension"])
                    .replace("unbalanced_force_tolerance = 1.0e-3", "unbalanced_force_tolerance = 3.0e-3")
                    .replace("law_residual_tolerance = 1.0e-4", "law_residual_tolerance = 1.0e-3")
                    .replace("check_interval = 50", f'check_interval = 50\nlateral_extension_tangent = "{tangent}"\n'
                                                    "light_contact_ratio = 0.05\n"
                                                    f"light_contact_period = {period}"))
    out = tmp_path / "lateral_coupling.json"
    run_yade(Path(__file__).parent / "yade_checks" / "lateral_coupling.py", case, out)
    result = json.loads(out.read_text())
    assert result["loaded"] > 200
    assert result["normal_angle_max"] < 1e-4          # radians: one step of the fastest grain
    assert result["offset_rel_diff_max"] < 1e-4
    assert result["offset_to_overlap_max"] > 0.05      # the coupling matters at these contacts
    assert result["fixed_point_rel_diff_max"] < 1e-6   # the iterations stop at a relative change of 1e-9
    # between updates each contact carries the tangent the case asks for (the coupled one is stiffer)
    assert result["uncapped"] > 100 and result["tangent_rel_diff_max"] < 1e-6
    if tangent == "pair":
        assert result["coupled_over_pair_max"] == 1.0
    else:
        assert result["coupled_over_pair_max"] > 1.01
    # the light contacts (L > 0.05 u at the update), their grains moved by 2 % of the overlap, carry the coupled law
    # one step later, the offsets following their grains' other forces: 5e-7 per contact (the pair law expanded to
    # second order about the update's overlap, the normals held); without the hook their constants are 7e-5 off it
    assert result["light_contacts"] > 0 and result["light_ratio"] == 0.05
    assert result["light_offset_to_overlap_min"] > 0.05
    assert result["light_period"] == period and len(result["light_rel_diff_by_step"]) == period
    if period == 1:
        assert result["light_rel_diff_max"] < 5e-6
    else:  # once in the period the hook refits them as at period 1 (1.6e-7); in the other steps they are off by
        # up to 6.4e-5, the unhooked error's size (benchmarks/results/packing_performance_notes.md, 2026-12-24)
        assert min(result["light_rel_diff_by_step"]) < 5e-6
        assert result["light_rel_diff_max"] < 5e-4


def test_poisson_corrected_random_packing_settles_at_the_hertz_damping(run_case):
    """Tatara + lateral extension at nu = 0.49 in a random packing at damping 0.2, 0.1-100 and 50-200 MPa: with the
    phased onset (law.lateral_extension_onset) and the light contacts re-imposed every step (light_contact_ratio =
    0.2) every level settles within the case's 40 000 steps (measured 506-4 940). With the contact onset the
    200 MPa level stalls (stress residual 2e-3 after 100 000 steps; with ratio 0 already the 31.6 MPa one), and
    without the hook other seeds stall at 31.6-141 MPa (benchmarks/results/packing_performance_notes.md). The hook
    runs right after the InteractionLoop; K0 rises with sigma' faster than Hertz's 1/3."""
    table, sidecar = only(run_case(SMOKE / "packing_random_poisson_smoke.toml"))
    assert sidecar["engines"] == ["ForceResetter", "InsertionSortCollider", "InteractionLoop", "PyRunner",
                                  "GlobalStiffnessTimeStepper", "TriaxialStressController", "NewtonIntegrator"]
    assert sidecar["case"]["law"]["lateral_extension_onset"] == "phased"
    assert sidecar["case"]["numerics"]["damping"] == 0.2 and len(table) == 12
    assert (table.steps < 40_000).all() and (table.stress_residual < 1e-4).all()
    assert (table.law_residual < 1e-3).all()  # the largest contact's; the test's force-weighted one is below 1e-4
    stress, bulk = table.effective_stress_pa.to_numpy(), table.bulk_modulus_pa.to_numpy()
    measured = np.isfinite(bulk)
    assert measured.sum() >= 5
    assert fit_power_law(stress[measured], bulk[measured]).exponent > 0.36


@pytest.mark.parametrize("smoke, tolerance", [("packing_sc_smoke", 1e-6), ("packing_fcc_smoke", 1e-6),
                                              ("packing_random_smoke", 2e-2)])
def test_stiffness_matrix_moduli_equal_the_probes(run_case, tmp_path, smoke, tolerance):
    """K from the packing's own stiffness matrix (analysis.stiffness_matrix, at the centre equilibrium: the level's
    K0 by default) against the DEM's probes of the same level (loading.probe_cross_check): the lattices to the
    probes' own secant error (Delta = 1e-3), a random packing to its probes' equilibrium tolerances (its probes of
    1e-2 catch small rearrangements)."""
    case = tmp_path / f"{smoke}.toml"
    text = (SMOKE / f"{smoke}.toml").read_text()
    case.write_text(text.replace("[loading]\n", "[loading]\nprobe_cross_check = true\n") if "[loading]" in text
                    else text + "\n[loading]\nprobe_cross_check = true\n")
    table, sidecar = only(run_case(case))
    assert sidecar["modulus_method"] == "stiffness_matrix" and sidecar["probes_run"]
    np.testing.assert_array_equal(table.bulk_modulus_pa, table.linear_bulk_modulus_pa)
    np.testing.assert_allclose(table.linear_bulk_modulus_pa, table.probe_bulk_modulus_pa, rtol=tolerance)
    assert (table.linear_bulk_modulus_equal_strain_pa >= table.linear_bulk_modulus_pa * (1 - 1e-9)).all()
    assert (table.linear_smallest_eigenvalue_ratio > -1e-4).all()
    assert "linear_shear_modulus_xy_pa" in sidecar["packing_columns"]


@pytest.mark.parametrize("smoke", ["packing_sc_smoke", "packing_random_smoke"])
def test_a_stiffness_matrix_level_costs_one_equilibrium(run_case, smoke):
    """The default modulus of assemblies: one equilibrium a level, no probe columns, K0 the matrix's."""
    table, sidecar = only(run_case(SMOKE / f"{smoke}.toml"))
    assert sidecar["modulus_method"] == "stiffness_matrix" and not sidecar["probes_run"]
    assert table.probe_bulk_modulus_pa.isna().all() and table.probe_volumetric_strain.isna().all()
    assert (table.linear_stress_control_stable == 1.0).all()  # else K0 and G0 would be left empty
    np.testing.assert_array_equal(table.bulk_modulus_pa, table.linear_bulk_modulus_pa)
    np.testing.assert_array_equal(table.shear_modulus_pa, table.linear_shear_modulus_pa)
    assert (table.bulk_modulus_pa > 0).all() and (table.shear_modulus_pa > 0).all()


def test_the_strain_jump_reaches_the_same_levels_in_fewer_steps(run_case, tmp_path):
    """numerics.level_approach = "strain_jump" on the frictional smoke packing (no shear probes, so every level
    after the first starts from the last one's stiffness matrix): the same acceptance test, fewer steps for the
    levels after the first, and K0 within 1 % and G0 within 3 % of the servo-only run (the level-cost benchmark's
    bounds, tests/test_level_step.py)."""
    text = (SMOKE / "packing_g0_smoke.toml").read_text().replace("shear_probe = true", "shear_probe = false")
    servo_case, jump_case = tmp_path / "servo.toml", tmp_path / "jump.toml"
    servo_case.write_text(text.replace('name = "packing_g0_smoke"', 'name = "servo"'))
    jump_case.write_text(text.replace('name = "packing_g0_smoke"', 'name = "jump"')
                         .replace("[numerics]\n", '[numerics]\nlevel_approach = "strain_jump"\n'))
    servo, _ = run_case(servo_case)["servo"]
    jump, sidecar = run_case(jump_case)["jump"]
    assert sidecar["case"]["numerics"]["level_approach"] == "strain_jump"
    assert (jump.stress_residual < 1e-4).all() and (jump.unbalanced_force < 1e-3).all()
    assert jump.steps.iloc[0] == servo.steps.iloc[0] and jump.steps.iloc[1:].sum() < servo.steps.iloc[1:].sum()
    np.testing.assert_allclose(jump.bulk_modulus_pa, servo.bulk_modulus_pa, rtol=0.01)
    np.testing.assert_allclose(jump.shear_modulus_pa, servo.shear_modulus_pa, rtol=0.03)


def test_enthalpy_minima_in_walls(run_case):
    """The walled box with its states found by enthalpy minimisation (grains and the six walls free): no growth
    steps, every wall at the level's stress and each level accepted by the unchanged servo test at its first check
    (50 steps; the wall contacts get the law's force before the first step, else the servo's kick took 300-400);
    the packing looser than the periodic cell's (the wall layers) but jammed."""
    table, sidecar = only(run_case(SMOKE / "packing_random_walls_minimised_smoke.toml"))
    assert sidecar["engines"] == ["ForceResetter", "InsertionSortCollider", "InteractionLoop",
                                  "GlobalStiffnessTimeStepper", "TriaxialStressController", "NewtonIntegrator"]
    assert sidecar["packing_preparation"]["compaction"] == "enthalpy_minimisation"
    assert sidecar["packing_preparation"]["growth_steps"] == 0
    assert (table.steps <= 50).all()
    assert (table.unbalanced_force < 1e-4).all() and (table.stress_residual < 1e-4).all()
    assert (table.porosity > 0.38).all() and (table.porosity < 0.50).all()
    assert (table.wall_contact_fraction > 0).all()
    assert np.all(np.diff(table.bulk_modulus_pa) > 0)
