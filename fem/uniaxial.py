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

import numpy as np

import fem  # noqa: F401
from fem import core, mesh as fmesh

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
    import ufl
    from dolfinx import fem as dfem, mesh as dmesh
    from petsc4py import PETSc

    start = time.perf_counter()
    strains = [float(s) for s in strains]
    young = 2.0 * shear_pa * (1.0 + poisson)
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
    overlap = core.positive_part(x[1] + u[1] - plate)
    energy = (core.neo_hookean_energy(deformation, shear_pa, poisson) * 2.0 * math.pi * r * dx
              + 0.5 * penalty * overlap ** 2 * 2.0 * math.pi * r * ds)
    residual = ufl.derivative(energy, u, ufl.TestFunction(V))
    jacobian = ufl.derivative(residual, u, ufl.TrialFunction(V))
    solver = core.NewtonSolver(residual, jacobian, u, bcs, energy if core.ENERGY_LINE_SEARCH else None)
    force_form = dfem.form(penalty * overlap * 2.0 * math.pi * r * ds)
    equator = core.nearest_node(V, [radius_m, 0.0])

    result = UniaxialResult([], [], [], [], [], mesh={**spec.as_dict(), "cells": msh.topology.index_map(2).size_local,
                                                         "dofs": V.dofmap.index_map.size_local * 2,
                                                         "penalty_pa_m": penalty})
    previous_strain = 0.0
    for strain in strains:
        if previous_strain > 0:  # predictor: scale the last solution to the new approach
            u.x.array[:] *= strain / previous_strain
        plate.value = radius_m * (1.0 - strain)
        force_scale = _hertz_force(strain * radius_m, radius_m, young, poisson)
        newton = solver.solve(force_scale, relative_tolerance)
        result.strains.append(strain)
        result.forces_n.append(float(dfem.assemble_scalar(force_form)))
        result.equator_displacement_m.append(float(u.x.array.reshape(-1, 2)[equator, 0]))
        result.newton_iterations.append(newton.iterations)
        result.residual_norms_n.append(newton.residual_norm)
        previous_strain = strain
    result.seconds = time.perf_counter() - start
    return result


def _hertz_force(approach_m: float, radius_m: float, young_pa: float, poisson: float) -> float:
    from analysis.contact import hertz

    return float(hertz.normal_force(approach_m, radius_m, young_pa, poisson))
