"""Command line of the FEM single-grain references.

    /usr/bin/python3 -m fem.run --study                 # six nu, both ranges -> reference/fem_package/
    /usr/bin/python3 -m fem.run --case cases/X.toml [--nu 0.2] [--levels 5] [--material hencky] [--formulation mixed]
                                                        [--penalty-factor 1e3] [--far-size-fraction 0.1]
                                                        [--range 1] [--one-mesh [--substeps 2]] [--out DIR]
    /usr/bin/python3 -m fem.run --uniaxial [--nu 0.2 ...] [--out DIR]   # F, U(R) vs strain 0-5 %

Run it single-threaded and niced: OMP_NUM_THREADS=1 nice -n 10 /usr/bin/python3 -m fem.run ...
Each isotropic run writes <run_id>.csv (analysis.records.LEVEL_COLUMNS) and <run_id>.json.
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import math
import sys
import time
from pathlib import Path

import fem
from analysis.cases import load_case
from analysis.fitting import fit_power_law
from analysis.records import LEVEL_COLUMNS, git_commit, write_json_atomic, write_rows_atomic
from analysis.reference import PACKAGE_FEM_DIR
from analysis.write_roots import allow_root
from fem import core, isotropic, load_path, mesh as fmesh, uniaxial
from fem.provenance import run_provenance

STUDY_CASE = fem.REPOSITORY_ROOT / "cases" / "fem" / "single_grain.toml"
# Published Abaqus C3D20R exponents (Constandinou & Hanley 2022): the nu = 0.01 and 0.49 ends only.
PUBLISHED_EXPONENTS = {(0, 0.01): 0.3488, (0, 0.49): 0.3650, (1, 0.01): 0.3999, (1, 0.49): 0.4446}


def fem_settings(elements_per_contact_radius: float, probe_approach: float) -> dict:
    element = "P2 Lagrange tetrahedra, curved (order-2) geometry"
    if core.FORMULATION == "mixed":
        element += ", P1 pressure (Taylor-Hood, perturbed Lagrangian)"
    return {"material_model": core.material_label(), "element": element, "formulation": core.FORMULATION,
            "model": "octant, three symmetry planes, three rigid frictionless penalty plates",
            "elements_per_contact_radius": elements_per_contact_radius,
            "contact_zone_factor": fmesh.CONTACT_ZONE_FACTOR, "far_size_fraction": fmesh.FAR_SIZE_FRACTION,
            "size_gradient": fmesh.SIZE_GRADIENT, "penalty_factor": core.PENALTY_FACTOR,
            "penalty_stages": isotropic.PENALTY_STAGES, "stage_tolerance": isotropic.STAGE_TOLERANCE,
            "smoothing_fraction": core.SMOOTHING_FRACTION,
            "newton_relative_tolerance": core.NEWTON_RELATIVE_TOLERANCE, "line_search": core.LINE_SEARCH,
            "volume_quadrature_degree": core.VOLUME_QUADRATURE_DEGREE,
            "contact_quadrature_degree": core.CONTACT_QUADRATURE_DEGREE,
            "bulk_modulus_method": "secant" if probe_approach > 0 else "tangent",
            "probe_approach": probe_approach}


def path_settings(one_mesh: bool, substeps: int) -> dict:
    """The sidecar's record of how the levels were reached: one mesh per range along one load path, or not."""
    if not one_mesh:
        return {"mesh_per": "level"}
    return {"mesh_per": "range", "substeps_per_level": substeps, "zone_margin": load_path.ZONE_MARGIN,
            "lead_in_start_fraction": load_path.LEAD_IN_START_FRACTION, "lead_in_steps": load_path.LEAD_IN_STEPS, "cutbacks": load_path.CUTBACKS,
            "aim_nudge": load_path.AIM_NUDGE, "aim_nudges": load_path.AIM_NUDGES}


def run_isotropic(run, out_dir: Path, elements_per_contact_radius: float = fmesh.ELEMENTS_PER_CONTACT_RADIUS,
                  probe_approach: float = 0.0, levels_override: int | None = None,
                  only_ranges: list[int] | None = None, one_mesh: bool = False, substeps: int = 1,
                  log=print) -> Path:
    """Every level of every range of one Run; writes <out>/<run_id>.csv and .json, returns the CSV path.

    ``one_mesh``: each range on one mesh along one load path (fem.load_path, the paper's way and the rate
    material's), each level reached in ``substeps`` increments; otherwise every level meshed afresh (the study)."""
    start = time.perf_counter()
    config = copy.deepcopy(run.config)  # the sidecar's case: the level count as run
    ranges = run.loading.ranges
    if levels_override:
        ranges = tuple(dataclasses.replace(stress_range, n_levels=levels_override) for stress_range in ranges)
        for stress_range in config["loading"]["ranges"]:
            stress_range["n_levels"] = levels_override
    radius = run.packing.radius_m
    shear = run.material.shear_modulus_pa
    nu = run.material.poisson_ratio
    young = run.young_modulus_pa
    rows, meshes, fits, failures = [], [], [], []
    for range_index, stress_range in enumerate(ranges):
        if only_ranges is not None and range_index not in only_ranges:
            continue
        guess = None
        range_rows = []
        levels = stress_range.levels_pa()
        path = (load_path.run_range(radius, shear, nu, list(levels), elements_per_contact_radius,
                                    fmesh.FAR_SIZE_FRACTION, substeps, core.PENALTY_FACTOR, log) if one_mesh else None)
        for level_index, target in enumerate(levels):
            try:
                level = next(path) if one_mesh else isotropic.run_level(
                    radius, shear, nu, target, approach_guess_m=guess,
                    elements_per_contact_radius=elements_per_contact_radius, probe_approach=probe_approach,
                    penalty_factor=core.PENALTY_FACTOR, far_size_fraction=fmesh.FAR_SIZE_FRACTION)
            except RuntimeError as error:  # recorded in the sidecar; the fit uses the levels that converged
                failures.append({"range_index": range_index, "level_index": level_index, "sigma_target_pa": target,
                                 "error": str(error)})
                log(f"{run.run_id} range {range_index} level {level_index}: FAILED {error}")
                if one_mesh:  # a load path cannot skip a state: the range ends here
                    break
                continue
            row = {"run_id": run.run_id, "packing": "single_grain", "law": core.material_label(),
                   "poisson_ratio": nu, "range_index": range_index, "level_index": level_index,
                   "sigma_target_pa": target, "effective_stress_pa": level.effective_stress_pa,
                   "wall_approach_m": level.wall_approach_m, "wall_force_n": level.wall_force_n,
                   "box_volume_m3": level.box_volume_m3, "bulk_modulus_pa": level.bulk_modulus_pa,
                   "probe_low_stress_pa": level.low.effective_stress_pa if level.low else "",
                   "probe_high_stress_pa": level.high.effective_stress_pa if level.high else "",
                   "probe_volumetric_strain": math.log(level.low.box_volume_m3 / level.high.box_volume_m3)
                   if level.low else "",
                   "steps": level.newton_iterations, "wall_seconds": level.seconds,
                   "stress_residual": level.effective_stress_pa / target - 1.0,
                   "law_residual": level.residual_norm_n / (target * radius ** 2)}
            range_rows.append(row)
            meshes.append({"range_index": range_index, "level_index": level_index, **level.mesh})
            log(f"{run.run_id} range {range_index} level {level_index}: sigma' {level.effective_stress_pa:.4e} Pa "
                f"K0 {level.bulk_modulus_pa:.5e} Pa, {level.newton_iterations} Newton its, "
                f"{level.mesh['dofs']} dofs, {level.seconds:.1f} s")
            if level_index + 1 < stress_range.n_levels:
                guess = isotropic.next_approach_guess(level, levels[level_index + 1],
                                                      radius, young, nu)
        rows.extend(range_rows)
        if len(range_rows) < 3:
            log(f"{run.run_id} range {range_index}: fewer than 3 levels, no exponent")
            continue
        fit = fit_power_law([r["effective_stress_pa"] for r in range_rows], [r["bulk_modulus_pa"] for r in range_rows])
        fits.append({"range_index": range_index, "sigma_min_pa": stress_range.sigma_min_pa,
                     "sigma_max_pa": stress_range.sigma_max_pa, "exponent": fit.exponent,
                     "exponent_stderr": fit.exponent_stderr, "r_squared": fit.r_squared,
                     "prefactor": fit.prefactor, "n_levels": fit.n_levels,
                     "published_fem_exponent": PUBLISHED_EXPONENTS.get((range_index, round(nu, 4)))})
        log(f"{run.run_id} range {range_index}: n = {fit.exponent:.4f} (R^2 {fit.r_squared:.5f})")
    out_dir.mkdir(parents=True, exist_ok=True)
    csv_path = out_dir / f"{run.run_id}.csv"
    write_rows_atomic(csv_path, rows, LEVEL_COLUMNS)
    write_json_atomic(csv_path.with_suffix(".json"), {
        "run_id": run.run_id, "case": config, "case_source": run.source, "fem": {**fem_settings(
            elements_per_contact_radius, probe_approach), **path_settings(one_mesh, substeps)}, "fits": fits, "meshes": meshes, "failed_levels": failures,
        "versions": core.versions(), "git": run_provenance(git_commit()), "wall_seconds": time.perf_counter() - start,
        "columns_note": "steps = Newton iterations; law_residual = final Newton residual norm / (sigma_target R^2); "
                        "probe_* empty when K0 is the exact tangent of the discrete problem"})
    return csv_path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--study", action="store_true", help=f"run {STUDY_CASE.relative_to(fem.REPOSITORY_ROOT)}")
    parser.add_argument("--case", type=Path, help="a case file (isotropic six-plate runs)")
    parser.add_argument("--uniaxial", action="store_true", help="uniaxial F and U(R) vs strain (see fem.uniaxial)")
    parser.add_argument("--nu", type=float, action="append", help="only these Poisson ratios (repeatable)")
    parser.add_argument("--levels", type=int, help="override n_levels of every range")
    parser.add_argument("--elements-per-contact-radius", type=float, default=fmesh.ELEMENTS_PER_CONTACT_RADIUS)
    parser.add_argument("--probe-approach", type=float, default=0.0,
                        help="0: exact tangent K0 (default); h > 0: secant of delta(1 -+ h)")
    parser.add_argument("--material", choices=core.MATERIALS, default=core.MATERIAL,
                        help="grain material (default: the study's neo_hookean; the others are candidates)")
    parser.add_argument("--formulation", choices=core.FORMULATIONS, default=core.FORMULATION,
                        help="displacement (default) or mixed: P2 displacement + P1 pressure, neo_hookean only")
    parser.add_argument("--penalty-factor", type=float, default=core.PENALTY_FACTOR,
                        help=f"contact penalty k = factor * E / h_contact (default {core.PENALTY_FACTOR:g})")
    parser.add_argument("--far-size-fraction", type=float, default=fmesh.FAR_SIZE_FRACTION,
                        help=f"element size far from the contacts / R (default {fmesh.FAR_SIZE_FRACTION:g})")
    parser.add_argument("--range", type=int, action="append", dest="ranges",
                        help="only these stress ranges of the case, by index (repeatable; default: all)")
    parser.add_argument("--one-mesh", action="store_true",
                        help="each stress range on one mesh along one load path (the paper's; needed by jaumann)")
    parser.add_argument("--substeps", type=int, default=1, help="with --one-mesh: increments from level to level")
    parser.add_argument("--out", type=Path, help="output directory (default: reference/fem_package/ for --study "
                                                 "and --uniaxial, else the case's outputs.directory)")
    args = parser.parse_args(argv)
    core.MATERIAL = args.material
    core.FORMULATION = args.formulation
    core.PENALTY_FACTOR = args.penalty_factor
    fmesh.FAR_SIZE_FRACTION = args.far_size_fraction
    if args.material in core.RATE_MATERIALS and not args.one_mesh:
        parser.error(f"--material {args.material} is a rate form: it needs --one-mesh (one load path)")
    if args.material in core.RATE_MATERIALS and args.uniaxial:
        parser.error(f"--material {args.material} is not written for the axisymmetric --uniaxial model")
    if args.substeps < 1:
        parser.error("--substeps must be at least 1")
    if args.formulation == "mixed" and args.material != "neo_hookean":
        parser.error("--formulation mixed is written for --material neo_hookean only")
    if args.out:
        allow_root(args.out)  # an output folder named on the command line
    if args.uniaxial:
        out = args.out or PACKAGE_FEM_DIR
        uniaxial.write_study(out, args.nu or uniaxial.STUDY_POISSON)
        return 0
    case = STUDY_CASE if args.study else args.case
    if case is None:
        parser.error("give --study, --case or --uniaxial")
    for run in load_case(case):
        nu = run.material.poisson_ratio
        if args.nu and not any(abs(nu - v) < 1e-12 for v in args.nu):
            continue
        out = args.out or (PACKAGE_FEM_DIR if args.study else fem.REPOSITORY_ROOT / run.outputs.directory)
        path = run_isotropic(run, out, args.elements_per_contact_radius, args.probe_approach, args.levels,
                             args.ranges, args.one_mesh, args.substeps, log=lambda text: print(text, flush=True))
        print(f"wrote {path}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
