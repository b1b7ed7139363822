"""Uniaxial (diametral) compression of one sphere between two rigid frictionless plates, axisymmetric.

Meridian quarter disk (r, z >= 0): u_r = 0 on the axis, u_z = 0 on the equatorial plane
(mirror symmetry), the plate at z = R - delta. The total strain is 2 delta / 2R = delta / R,
delta being each plate's approach to the centre (Tatara's delta). Outputs per strain: the
plate force F, the equator's radial displacement U(R) (the lateral extension), Newton
iterations and residual.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import fem  # noqa: F401
from analysis.contact import hertz, tatara
from analysis.records import git_commit, write_json_atomic, write_rows_atomic
from fem import core, mesh as fmesh, sphere_series
from fem.isotropic import PENALTY_STAGES, STAGE_TOLERANCE
from fem.provenance import run_provenance

DEFAULT_STRAINS = tuple(np.round(np.arange(0.0025, 0.05001, 0.0025), 6))


@dataclass
class UniaxialResult:
    strains: list[float]
    forces_n: list[float]
    equator_displacement_m: list[float]
    newton_iterations: list[int]
    residual_norms_n: list[float]
    mesh: dict = field(default_factory=dict)
    seconds: float = 0.0


def hertz_contact_radius(radius_m: float, approach_m: float) -> float:
    return math.sqrt(radius_m * approach_m)


def uniaxial_mesh_spec(radius_m: float, strain_min: float, strain_max: float,
                       elements_per_contact_radius: float = fmesh.ELEMENTS_PER_CONTACT_RADIUS,
                       far_size_fraction: float = fmesh.FAR_SIZE_FRACTION) -> fmesh.MeshSpec:
    """Fine size a(strain_min)/N, uniform out to 1.5 x 1.2 a(strain_max) (a = sqrt(R delta))."""
    fine = fmesh.contact_sizes(radius_m, hertz_contact_radius(radius_m, strain_min * radius_m),
                               elements_per_contact_radius, far_size_fraction)
    zone = fmesh.CONTACT_ZONE_FACTOR * 1.2 * hertz_contact_radius(radius_m, strain_max * radius_m)
    return fmesh.MeshSpec(radius_m, fine.contact_size_m, zone, fine.far_size_m)


def run_uniaxial(radius_m: float, shear_pa: float, poisson: float, strains=DEFAULT_STRAINS,
                 spec: fmesh.MeshSpec | None = None, penalty_factor: float = core.PENALTY_FACTOR,
                 relative_tolerance: float = core.NEWTON_RELATIVE_TOLERANCE) -> UniaxialResult:
    """Load the plate through ``strains`` (delta/R, increasing), continuation from each solution."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx
    from dolfinx import fem as dfem, mesh as dmesh
    from petsc4py import PETSc

    start = time.perf_counter()
    strains = [float(s) for s in strains]
    young = float(hertz.young_modulus(shear_pa, poisson))
    spec = spec or uniaxial_mesh_spec(radius_m, min(strains), max(strains))
    msh, facet_tags = fmesh.axisymmetric_quarter_disk(spec)
    V = dfem.VectorFunctionSpace(msh, ("CG", 2))
    u = dfem.Function(V)
    fdim = msh.topology.dim - 1
    axis_dofs = dfem.locate_dofs_topological(V.sub(0), fdim, facet_tags.find(fmesh.PLANE_X0))
    base_dofs = dfem.locate_dofs_topological(V.sub(1), fdim, facet_tags.find(fmesh.PLANE_Y0))
    bcs = [dfem.dirichletbc(PETSc.ScalarType(0.0), axis_dofs, V.sub(0)),
           dfem.dirichletbc(PETSc.ScalarType(0.0), base_dofs, V.sub(1))]

    x = ufl.SpatialCoordinate(msh)
    r = x[0]
    grad = ufl.grad(u)
    deformation = ufl.as_matrix([[1.0 + grad[0, 0], grad[0, 1], 0.0],
                                 [grad[1, 0], 1.0 + grad[1, 1], 0.0],
                                 [0.0, 0.0, 1.0 + u[0] / r]])
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": core.VOLUME_QUADRATURE_DEGREE})
    ds = ufl.Measure("ds", domain=msh, subdomain_data=facet_tags,
                     metadata={"quadrature_degree": core.CONTACT_QUADRATURE_DEGREE})(fmesh.SPHERE)
    plate = dfem.Constant(msh, PETSc.ScalarType(radius_m))
    penalty = penalty_factor * young / spec.contact_size_m
    penalty_constant = dfem.Constant(msh, PETSc.ScalarType(penalty))
    width = dfem.Constant(msh, PETSc.ScalarType(1e-12 * radius_m))
    gap = x[1] + u[1] - plate
    contact_energy = penalty_constant * core.smoothed_penalty_energy(gap, width) * 2.0 * math.pi * r * ds
    test = ufl.TestFunction(V)
    residual = (core.elastic_residual(u, test, deformation, 2.0 * math.pi * r, dx, shear_pa, poisson)
                + ufl.derivative(contact_energy, u, test))
    jacobian = ufl.derivative(residual, u, ufl.TrialFunction(V))
    line_search_energy = None
    if core.ENERGY_LINE_SEARCH and core.MATERIAL not in core.STRESS_MATERIALS:
        line_search_energy = core.strain_energy(deformation, shear_pa, poisson) * 2.0 * math.pi * r * dx + contact_energy
    solver = core.NewtonSolver(residual, jacobian, u, bcs, line_search_energy)
    force_form = dfem.form(penalty_constant * core.smoothed_positive_part(gap, width) * 2.0 * math.pi * r * ds)
    equator = core.nearest_node(V, [radius_m, 0.0])

    result = UniaxialResult([], [], [], [], [], mesh={**spec.as_dict(), "cells": msh.topology.index_map(2).size_local,
                                                         "dofs": V.dofmap.index_map.size_local * 2,
                                                         "penalty_pa_m": penalty})

    def solve_from_rest(force_scale, approach):
        def set_penalty_fraction(fraction):
            penalty_constant.value = penalty * fraction
            width.value = core.smoothing_width(penalty * fraction, young, poisson, radius_m, approach)

        return core.solve_from_rest(solver, u, set_penalty_fraction, force_scale, relative_tolerance,
                                    PENALTY_STAGES, STAGE_TOLERANCE)

    def set_strain(strain):
        plate.value = radius_m * (1.0 - strain)
        width.value = core.smoothing_width(penalty, young, poisson, radius_m, strain * radius_m)
        return _hertz_force(strain * radius_m, radius_m, young, poisson)

    def advance(previous, strain, depth=0):
        """Continuation previous -> strain from the last solution; on failure, halve the step."""
        saved = u.x.array.copy()
        force_scale = set_strain(strain)
        u.x.array[:] *= strain / previous
        try:
            return solver.solve(force_scale, relative_tolerance)
        except RuntimeError:
            u.x.array[:] = saved
            if depth >= 4:
                raise
            middle = 0.5 * (previous + strain)
            first = advance(previous, middle, depth + 1)
            second = advance(middle, strain, depth + 1)
            second.iterations += first.iterations
            return second

    previous_strain = 0.0
    for strain in strains:
        if previous_strain > 0:
            try:
                newton = advance(previous_strain, strain)
            except RuntimeError:
                newton = solve_from_rest(set_strain(strain), strain * radius_m)
        else:
            newton = solve_from_rest(set_strain(strain), strain * radius_m)
        result.strains.append(strain)
        result.forces_n.append(float(dfem.assemble_scalar(force_form)))
        result.equator_displacement_m.append(float(u.x.array.reshape(-1, 2)[equator, 0]))
        result.newton_iterations.append(newton.iterations)
        result.residual_norms_n.append(newton.residual_norm)
        previous_strain = strain
    result.seconds = time.perf_counter() - start
    return result


def _hertz_force(approach_m: float, radius_m: float, young_pa: float, poisson: float) -> float:
    return float(hertz.normal_force(approach_m, radius_m, young_pa, poisson))


def run_linear_traction(radius_m: float, shear_pa: float, poisson: float, force_n: float,
                        contact_radius_m: float, elements_per_contact_radius: float = 8.0,
                        far_size_fraction: float = 0.1) -> dict:
    """Small-strain linear elasticity, axisymmetric, a Hertzian pressure cap of radius a carrying F
    at each pole (no contact, no plate): the equator's radial displacement U(R). An independent
    check of U at vanishing load (no penalty, no hyperelasticity, no contact set)."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx
    from dolfinx import fem as dfem
    from dolfinx.fem.petsc import LinearProblem
    from petsc4py import PETSc

    spec = fmesh.MeshSpec(radius_m, contact_radius_m / elements_per_contact_radius,
                          fmesh.CONTACT_ZONE_FACTOR * 1.5 * contact_radius_m, far_size_fraction * radius_m)
    msh, facet_tags = fmesh.axisymmetric_quarter_disk(spec)
    V = dfem.VectorFunctionSpace(msh, ("CG", 2))
    fdim = msh.topology.dim - 1
    bcs = [dfem.dirichletbc(PETSc.ScalarType(0.0), dfem.locate_dofs_topological(V.sub(0), fdim, facet_tags.find(fmesh.PLANE_X0)), V.sub(0)),
           dfem.dirichletbc(PETSc.ScalarType(0.0), dfem.locate_dofs_topological(V.sub(1), fdim, facet_tags.find(fmesh.PLANE_Y0)), V.sub(1))]
    x = ufl.SpatialCoordinate(msh)
    r = x[0]
    lam = core.lame_lambda(shear_pa, poisson)

    def strain(w):
        g = ufl.grad(w)
        return ufl.as_matrix([[g[0, 0], 0.5 * (g[0, 1] + g[1, 0]), 0.0],
                              [0.5 * (g[0, 1] + g[1, 0]), g[1, 1], 0.0],
                              [0.0, 0.0, w[0] / r]])

    def stress(w):
        e = strain(w)
        return 2.0 * shear_pa * e + lam * ufl.tr(e) * ufl.Identity(3)

    # Hertzian cap: p = p0 sqrt(1 - (rho/a)^2), rho = r on the surface; p0 so that the axial force is F
    # (the load shape of fem.sphere_series.equator_displacement with contact_radius_m = a).
    psi_a = math.asin(contact_radius_m / radius_m)
    psi = np.linspace(0.0, psi_a, 20001)
    shape = np.sqrt(np.clip(1.0 - (np.sin(psi) / math.sin(psi_a)) ** 2, 0.0, None))
    axial = np.trapz(2.0 * math.pi * radius_m ** 2 * shape * np.cos(psi) * np.sin(psi), psi)
    p0 = force_n / axial
    rho = r / contact_radius_m
    pressure = p0 * ufl.sqrt(ufl.conditional(ufl.lt(rho, 1.0), 1.0 - rho ** 2, 0.0))
    normal = x / radius_m
    ds = ufl.Measure("ds", domain=msh, subdomain_data=facet_tags,
                     metadata={"quadrature_degree": 8})(fmesh.SPHERE)
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 4})
    a_form = ufl.inner(stress(u), strain(v)) * 2.0 * math.pi * r * dx
    l_form = -pressure * ufl.dot(normal, v) * 2.0 * math.pi * r * ds
    problem = LinearProblem(a_form, l_form, bcs=bcs, petsc_options={"ksp_type": "preonly", "pc_type": "lu",
                                                                    "pc_factor_mat_solver_type": "mumps"})
    solution = problem.solve()
    equator = core.nearest_node(V, [radius_m, 0.0])
    applied = float(dfem.assemble_scalar(dfem.form(pressure * normal[1] * 2.0 * math.pi * r * ds)))
    return {"equator_displacement_m": float(solution.x.array.reshape(-1, 2)[equator, 0]),
            "applied_force_n": applied, "dofs": V.dofmap.index_map.size_local * 2,
            "contact_size_m": spec.contact_size_m}


STUDY_POISSON = (0.01, 0.1, 0.2, 0.3, 0.4, 0.49)
STUDY_ELEMENTS_PER_CONTACT_RADIUS = 6.0  # a(0.25 %)/6 at the contact; N = 3, 5, 8 in benchmarks/fem_convergence.py
STUDY_RADIUS_M = 1.0e-3
STUDY_SHEAR_PA = 29.0e9
UNIAXIAL_COLUMNS = ["poisson_ratio", "young_modulus_pa", "radius_m", "total_strain", "wall_approach_m",
                    "wall_force_n", "tatara_force_n", "hertz_force_n", "force_over_tatara", "force_over_hertz",
                    "equator_displacement_m", "equation_6_1_m", "displacement_over_equation_6_1",
                    "series_point_load_m", "displacement_over_series", "newton_iterations", "residual_norm_n"]
U_CHECK_COLUMNS = ["poisson_ratio", "method", "contact_radius_over_r", "elements_per_contact_radius", "dofs",
                   "displacement_per_force_m_n", "over_equation_6_1", "over_series_point_load"]


def write_study(out_dir, poissons=STUDY_POISSON, strains=DEFAULT_STRAINS) -> None:
    """F and U(R) vs strain at each nu (fem_uniaxial.csv/.json) and the U(R) cross-check of the
    neo-Hookean contact FEM, the linear-elastic traction FEM and the Legendre series
    (fem_lateral_extension_check.csv)."""
    out_dir = Path(out_dir)
    start = time.perf_counter()
    rows, checks, meshes = [], [], []
    radius, shear = STUDY_RADIUS_M, STUDY_SHEAR_PA
    for nu in poissons:
        young = float(hertz.young_modulus(shear, nu))
        result = None
        # If Newton fails from rest at the smallest strain (seen at nu = 0.49: an inverted element
        # under the first step on the finest contact mesh), start at 0.5 % strain instead.
        for first in (min(strains), 0.005):
            run_strains = [s for s in strains if s >= first - 1e-12]
            spec = uniaxial_mesh_spec(radius, first, max(strains), STUDY_ELEMENTS_PER_CONTACT_RADIUS)
            try:
                result = run_uniaxial(radius, shear, nu, run_strains, spec)
                break
            except RuntimeError as error:
                print(f"uniaxial nu={nu} from strain {first}: {error}", flush=True)
        if result is None:
            continue
        print(f"uniaxial nu={nu}: F(5 %) = {result.forces_n[-1]:.6g} N, {result.seconds:.1f} s", flush=True)
        meshes.append({"poisson_ratio": nu, **result.mesh, "seconds": result.seconds})
        series_unit = sphere_series.equator_displacement(1.0, radius, young, nu)
        for strain, force, disp, its, res in zip(result.strains, result.forces_n, result.equator_displacement_m,
                                                 result.newton_iterations, result.residual_norms_n):
            f_t = float(tatara.normal_force(strain * radius, radius, young, nu))
            f_h = float(hertz.normal_force(strain * radius, radius, young, nu))
            eq61 = sphere_series.equation_6_1(force, radius, young, nu)
            rows.append({"poisson_ratio": nu, "young_modulus_pa": young, "radius_m": radius, "total_strain": strain,
                         "wall_approach_m": strain * radius, "wall_force_n": force, "tatara_force_n": f_t,
                         "hertz_force_n": f_h, "force_over_tatara": force / f_t, "force_over_hertz": force / f_h,
                         "equator_displacement_m": disp, "equation_6_1_m": eq61,
                         "displacement_over_equation_6_1": disp / eq61, "series_point_load_m": series_unit * force,
                         "displacement_over_series": disp / (series_unit * force), "newton_iterations": its,
                         "residual_norm_n": res})
        eq61_unit = sphere_series.equation_6_1(1.0, radius, young, nu)
        checks.append({"poisson_ratio": nu, "method": "series_point_load", "contact_radius_over_r": 0.0,
                       "elements_per_contact_radius": "", "dofs": "", "displacement_per_force_m_n": series_unit,
                       "over_equation_6_1": series_unit / eq61_unit, "over_series_point_load": 1.0})
        for a_over_r in (0.2, 0.1, 0.05):
            series_a = sphere_series.equator_displacement(1.0, radius, young, nu, contact_radius_m=a_over_r * radius)
            checks.append({"poisson_ratio": nu, "method": "series_hertz_cap", "contact_radius_over_r": a_over_r,
                           "elements_per_contact_radius": "", "dofs": "", "displacement_per_force_m_n": series_a,
                           "over_equation_6_1": series_a / eq61_unit, "over_series_point_load": series_a / series_unit})
            for n_el in (4.0, 8.0):
                lin = run_linear_traction(radius, shear, nu, 1.0, a_over_r * radius, n_el)
                per_force = lin["equator_displacement_m"] / lin["applied_force_n"]
                checks.append({"poisson_ratio": nu, "method": "linear_fem_hertz_cap", "contact_radius_over_r": a_over_r,
                               "elements_per_contact_radius": n_el, "dofs": lin["dofs"],
                               "displacement_per_force_m_n": per_force, "over_equation_6_1": per_force / eq61_unit,
                               "over_series_point_load": per_force / series_unit})
        first = next(r for r in rows if r["poisson_ratio"] == nu)
        checks.append({"poisson_ratio": nu, "method": f"neo_hookean_contact_fem_strain{first['total_strain']:g}",
                       "contact_radius_over_r": math.sqrt(first["total_strain"]),
                       "elements_per_contact_radius": STUDY_ELEMENTS_PER_CONTACT_RADIUS,
                       "dofs": result.mesh["dofs"],
                       "displacement_per_force_m_n": first["equator_displacement_m"] / first["wall_force_n"],
                       "over_equation_6_1": first["displacement_over_equation_6_1"],
                       "over_series_point_load": first["displacement_over_series"]})
    write_rows_atomic(out_dir / "fem_uniaxial.csv", rows, UNIAXIAL_COLUMNS)
    write_rows_atomic(out_dir / "fem_lateral_extension_check.csv", checks, U_CHECK_COLUMNS)
    write_json_atomic(out_dir / "fem_uniaxial.json", {
        "what": "axisymmetric uniaxial compression, P2, penalty plate; U(R) checks", "material_model": core.material_label(),
        "shear_modulus_pa": shear, "radius_m": radius, "strains": list(strains), "meshes": meshes,
        "penalty_factor": core.PENALTY_FACTOR, "newton_relative_tolerance": core.NEWTON_RELATIVE_TOLERANCE,
        "versions": core.versions(), "git": run_provenance(git_commit()), "wall_seconds": time.perf_counter() - start})
