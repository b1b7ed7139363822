"""Isotropic compression of one sphere by six rigid frictionless plates, one octant.

The octant x, y, z >= 0 with u_i = 0 on the plane x_i = 0 (three mirror planes) and three
plates x_i = R - delta. By symmetry each plate of the octant carries a quarter of the full
wall force: F = 4 F_octant_plate. Box side s = 2R - 2 delta, sigma' = F / s^2, V = s^3.

Each stress level is meshed afresh with the element size at the contacts a/N, a the Hertz
contact radius at the level's estimated force (so the cost does not depend on stress), and
solved at two wall approaches delta (1 -+ h) on that same mesh (the displacement probes).
K0 = (sigma+ - sigma-) / ln(V- / V+) is the secant of the two; the level's sigma', F and delta
are the geometric means of the two probes (exact to O(h^2), i.e. ~1e-5 relative at h = 0.01).

Probe size h = 0.01 (DEFAULT_PROBE_APPROACH): the central secant of F ~ delta^(3/2) has a
relative truncation error h^2 |f'''/f'| delta^2 / 6 ~ 4e-6, while the Newton tolerance
(1e-9 of the plate force) puts a noise of ~1e-9/h ~ 1e-7 on K0; a stress probe of 1e-3 (the
DEM's) would raise that noise to ~1e-6 and make K0 sensitive to the contact set's
discreteness (quadrature points entering contact), for no gain in truncation error.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

import fem  # noqa: F401
from analysis import single_grain
from analysis.contact.hertz import young_modulus
from analysis.contact.law import make_law
from fem import core, mesh as fmesh, rate_history

DEFAULT_PROBE_APPROACH = 0.01
# Penalty continuation from rest (fractions of the full penalty), tried in order until Newton
# converges; intermediate stages are solved only to STAGE_TOLERANCE (they are predictors).
PENALTY_STAGES = ((1.0e-2, 1.0), (1.0e-3, 1.0e-2, 1.0e-1, 1.0), (1.0e-4, 1.0e-3, 1.0e-2, 3.0e-2, 1.0e-1, 3.0e-1, 1.0))
STAGE_TOLERANCE = 1.0e-4


@dataclass
class ProbeState:
    approach_m: float
    wall_force_n: float
    plate_forces_n: tuple[float, float, float]
    effective_stress_pa: float
    box_volume_m3: float
    newton_iterations: int
    residual_norm_n: float


@dataclass
class LevelResult:
    """One stress level. ``method`` is "tangent" (K0 from dF/d delta at one state) or "secant"
    (two displacement probes delta (1 -+ h) on one mesh; the state is their geometric mean)."""

    sigma_target_pa: float
    method: str
    state: ProbeState
    bulk_modulus_pa: float
    local_stress_exponent: float  # d ln sigma' / d ln delta, used to aim the next level
    low: ProbeState | None = None
    high: ProbeState | None = None
    mesh: dict = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def effective_stress_pa(self) -> float:
        return self.state.effective_stress_pa

    @property
    def wall_force_n(self) -> float:
        return self.state.wall_force_n

    @property
    def wall_approach_m(self) -> float:
        return self.state.approach_m

    @property
    def box_volume_m3(self) -> float:
        return self.state.box_volume_m3

    @property
    def newton_iterations(self) -> int:
        return sum(p.newton_iterations for p in (self.low, self.high) if p is not None) or self.state.newton_iterations

    @property
    def residual_norm_n(self) -> float:
        return max(p.residual_norm_n for p in (self.state, self.low, self.high) if p is not None)


def tangent_bulk_modulus(force_n: float, force_slope_n_m: float, radius_m: float, approach_m: float) -> float:
    """K0 = (d sigma'/d delta) / (d eps_v/d delta) with s = 2(R - delta): sigma' = F/s^2, eps_v = -3 ln s."""
    side = 2.0 * (radius_m - approach_m)
    return (force_slope_n_m / side + 4.0 * force_n / side ** 2) / 6.0


def tangent_stress_exponent(force_n: float, force_slope_n_m: float, radius_m: float, approach_m: float) -> float:
    """d ln sigma'/d ln delta at a state with sigma' = F/s^2, s = 2(R - delta): (F'/s^2 + 4F/s^3) delta / sigma'
    (the local exponent that aims the next level)."""
    side = 2.0 * (radius_m - approach_m)
    stress = force_n / side ** 2
    return (force_slope_n_m / side ** 2 + 4.0 * force_n / side ** 3) * approach_m / stress


def _geometric_mean_state(low: ProbeState, high: ProbeState) -> ProbeState:
    mean = lambda a, b: math.sqrt(a * b)  # noqa: E731
    return ProbeState(mean(low.approach_m, high.approach_m), mean(low.wall_force_n, high.wall_force_n),
                      tuple(mean(a, b) for a, b in zip(low.plate_forces_n, high.plate_forces_n)),
                      mean(low.effective_stress_pa, high.effective_stress_pa),
                      mean(low.box_volume_m3, high.box_volume_m3),
                      low.newton_iterations + high.newton_iterations, max(low.residual_norm_n, high.residual_norm_n))


def hertz_approach(effective_stress_pa: float, radius_m: float, young_pa: float, poisson: float) -> float:
    """delta of the Hertz single grain at sigma' (analysis.single_grain with the Hertz law)."""
    law = make_law({"base": "hertz", "lateral_extension": False, "roughness": "none"}, young_pa, poisson)
    return single_grain.grain_state(law, effective_stress_pa, radius_m).wall_approach_m


class OctantModel:
    """The octant problem on one mesh; :meth:`solve` moves the plates to an approach delta."""

    def __init__(self, radius_m: float, shear_pa: float, poisson: float, spec: fmesh.MeshSpec,
                 penalty_factor: float = core.PENALTY_FACTOR):
        import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx
        from dolfinx import fem as dfem
        from petsc4py import PETSc

        self.radius = radius_m
        self.history = None  # RateHistory of a rate material (core.RATE_MATERIALS), else None
        self.committed_displacement, self.committed_approach = None, 0.0  # the load path's last accepted state
        self.young = float(young_modulus(shear_pa, poisson))
        self.spec = spec
        msh, facet_tags = fmesh.octant(spec)
        self.msh = msh
        mixed = core.FORMULATION == "mixed"
        if mixed and core.MATERIAL != "neo_hookean":
            raise ValueError(f"the mixed formulation is written for neo_hookean, not {core.MATERIAL!r}")
        displacement_element = ufl.VectorElement("Lagrange", msh.ufl_cell(), 2)
        element = (ufl.MixedElement([displacement_element, ufl.FiniteElement("Lagrange", msh.ufl_cell(), 1)])
                   if mixed else displacement_element)
        V = dfem.FunctionSpace(msh, element)
        displacement_space = V.sub(0) if mixed else V
        self.u = state = dfem.Function(V)  # the displacement, or (displacement, pressure)
        test = ufl.TestFunction(V)
        u, v = (ufl.split(state)[0], ufl.split(test)[0]) if mixed else (state, test)
        fdim = msh.topology.dim - 1
        bcs = []
        for component, tag in enumerate((fmesh.PLANE_X0, fmesh.PLANE_Y0, fmesh.PLANE_Z0)):
            subspace = displacement_space.sub(component)
            dofs = dfem.locate_dofs_topological(subspace, fdim, facet_tags.find(tag))
            bcs.append(dfem.dirichletbc(PETSc.ScalarType(0.0), dofs, subspace))
        x = ufl.SpatialCoordinate(msh)
        # the default scheme named, as a rate material's quadrature-space stress requires (fem.rate_history)
        dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": core.VOLUME_QUADRATURE_DEGREE,
                                                     "quadrature_scheme": "default"})
        ds = ufl.Measure("ds", domain=msh, subdomain_data=facet_tags,
                         metadata={"quadrature_degree": core.CONTACT_QUADRATURE_DEGREE})(fmesh.SPHERE)
        self.plate = dfem.Constant(msh, PETSc.ScalarType(radius_m))
        self.penalty = penalty_factor * self.young / spec.contact_size_m
        self.penalty_constant = penalty = dfem.Constant(msh, PETSc.ScalarType(self.penalty))
        self.poisson = poisson
        self.width = dfem.Constant(msh, PETSc.ScalarType(1e-12 * radius_m))
        overlaps = [x[i] + u[i] - self.plate for i in range(3)]
        contact_energy = sum(penalty * core.smoothed_penalty_energy(g, self.width) * ds for g in overlaps)
        if mixed:
            deformation = ufl.Identity(3) + ufl.grad(u)
            energy = core.neo_hookean_mixed_energy(deformation, ufl.split(state)[1], shear_pa, poisson) * dx
            residual = ufl.derivative(energy + contact_energy, state, test)
        elif core.MATERIAL in core.RATE_MATERIALS:
            energy = None
            self.history = rate_history.RateHistory(msh, V, state, shear_pa, poisson)
            deformation = ufl.Identity(3) + ufl.grad(state)
            stress = core.cauchy_to_first_piola(deformation, self.history.stress_expression)
            residual = ufl.inner(stress, ufl.grad(test)) * dx + ufl.derivative(contact_energy, state, test)
        else:
            energy = None
            residual = (core.elastic_residual(state, test, ufl.Identity(3) + ufl.grad(state), 1.0, dx, shear_pa,
                                              poisson) + ufl.derivative(contact_energy, state, test))
        jacobian = ufl.derivative(residual, state, ufl.TrialFunction(V))
        line_search_energy = energy + contact_energy if core.ENERGY_LINE_SEARCH and energy is not None else None
        self.solver = core.NewtonSolver(residual, jacobian, state, bcs, line_search_energy)
        self.force_forms = [dfem.form(penalty * core.smoothed_positive_part(g, self.width) * ds) for g in overlaps]
        # Tangent: R(u, delta) = 0 -> J du/ddelta = -dR/ddelta, with dg_i/ddelta = 1 at fixed u.
        slopes = [core.smoothed_positive_part_slope(g, self.width) for g in overlaps]
        self.tangent_rhs = -sum(penalty * slopes[i] * v[i] * ds for i in range(3))
        self.du_ddelta = dfem.Function(V)
        du_ddelta = ufl.split(self.du_ddelta)[0] if mixed else self.du_ddelta
        self.force_slope_forms = [dfem.form(penalty * slopes[i] * (du_ddelta[i] + 1.0) * ds) for i in range(3)]
        self.dofs = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
        self.cells = msh.topology.index_map(3).size_local
        self._approach = 0.0

    def solve(self, approach_m: float, force_scale_n: float,
              relative_tolerance: float = core.NEWTON_RELATIVE_TOLERANCE) -> ProbeState:
        from dolfinx import fem as dfem  # lazy: heavy and optional, fem/ imports without FEniCSx

        self.plate.value = self.radius - approach_m
        width = lambda k: core.smoothing_width(k, self.young, self.poisson, self.radius, approach_m)  # noqa: E731
        self.width.value = width(self.penalty)
        if self._approach > 0:  # predictor: scale the previous solution to the new approach
            self.u.x.array[:] *= approach_m / self._approach
            newton = self.solver.solve(force_scale_n, relative_tolerance)
        else:
            newton = self._solve_from_rest(force_scale_n, relative_tolerance, width)
        self._approach = approach_m
        plate_forces = tuple(float(dfem.assemble_scalar(form)) for form in self.force_forms)
        force = 4.0 * float(np.mean(plate_forces))
        side = 2.0 * (self.radius - approach_m)
        return ProbeState(approach_m, force, plate_forces, force / side ** 2, side ** 3,
                          newton.iterations, newton.residual_norm)

    def commit(self) -> None:
        """Accept the current solution as the last converged state of the load path (a rate material's stress
        and deformation are updated from it) and remember it, to come back to (:meth:`restore_committed`)."""
        if self.history is not None:
            self.history.commit()
        self.committed_displacement = self.u.x.array.copy()
        self.committed_approach = self._approach

    def restore_committed(self) -> None:
        """Back to the last committed state (rest if none), e.g. after a load increment that did not converge."""
        if self.committed_displacement is None:
            self.u.x.array[:] = 0.0
        else:
            self.u.x.array[:] = self.committed_displacement
        self.u.x.scatter_forward()
        self._approach = self.committed_approach

    def _solve_from_rest(self, force_scale_n, relative_tolerance, width):
        """First solve on this mesh, from u = 0: penalty continuation (soft -> full stiffness),
        the soft stages to a loose tolerance. If Newton fails, restart from rest with more stages."""
        def set_penalty_fraction(fraction):
            self.penalty_constant.value = self.penalty * fraction
            self.width.value = width(self.penalty * fraction)

        return core.solve_from_rest(self.solver, self.u, set_penalty_fraction, force_scale_n, relative_tolerance,
                                    PENALTY_STAGES, STAGE_TOLERANCE)

    def force_slope(self) -> float:
        """dF/d(delta) of the full-sphere wall force at the current solution [N/m] (one linear solve)."""
        from dolfinx import fem as dfem  # lazy: heavy and optional, fem/ imports without FEniCSx

        self.solver.sensitivity(self.tangent_rhs, self.du_ddelta)
        return 4.0 * float(np.mean([dfem.assemble_scalar(form) for form in self.force_slope_forms]))

    def mesh_info(self) -> dict:
        return {**self.spec.as_dict(), "cells": self.cells, "dofs": self.dofs, "penalty_pa_m": self.penalty}


def run_level(radius_m: float, shear_pa: float, poisson: float, sigma_target_pa: float,
              approach_guess_m: float | None = None,
              elements_per_contact_radius: float = fmesh.ELEMENTS_PER_CONTACT_RADIUS,
              far_size_fraction: float = fmesh.FAR_SIZE_FRACTION,
              probe_approach: float = 0.0,
              penalty_factor: float = core.PENALTY_FACTOR,
              relative_tolerance: float = core.NEWTON_RELATIVE_TOLERANCE) -> LevelResult:
    """One stress level, meshed for the Hertz contact radius a at the target (size a/N).

    ``probe_approach`` = 0 (default): solve at delta and take the exact tangent dF/d delta of
    the discrete problem (one extra linear solve). ``probe_approach`` = h > 0: the secant of two
    solves at delta (1 -+ h) on the same mesh.
    """
    start = time.perf_counter()
    young = float(young_modulus(shear_pa, poisson))
    hertz = hertz_approach(sigma_target_pa, radius_m, young, poisson)
    approach = approach_guess_m if approach_guess_m is not None else hertz
    spec = fmesh.contact_sizes(radius_m, math.sqrt(radius_m * hertz), elements_per_contact_radius,
                               far_size_fraction)
    model = OctantModel(radius_m, shear_pa, poisson, spec, penalty_factor)
    force_scale = sigma_target_pa * radius_m ** 2  # the octant plate force, ~ sigma' (2R)^2 / 4
    info = model.mesh_info()
    info["hertz_contact_radius_m"] = math.sqrt(radius_m * hertz)
    info["hertz_approach_m"] = hertz
    if probe_approach > 0:
        low = model.solve(approach * (1.0 - probe_approach), force_scale, relative_tolerance)
        high = model.solve(approach * (1.0 + probe_approach), force_scale, relative_tolerance)
        modulus = (high.effective_stress_pa - low.effective_stress_pa) / math.log(low.box_volume_m3 / high.box_volume_m3)
        exponent = math.log(high.effective_stress_pa / low.effective_stress_pa) / math.log(high.approach_m / low.approach_m)
        return LevelResult(sigma_target_pa, "secant", _geometric_mean_state(low, high), modulus, exponent, low, high,
                           info, time.perf_counter() - start)
    state = model.solve(approach, force_scale, relative_tolerance)
    slope = model.force_slope()
    modulus = tangent_bulk_modulus(state.wall_force_n, slope, radius_m, approach)
    exponent = tangent_stress_exponent(state.wall_force_n, slope, radius_m, approach)
    info["force_slope_n_m"] = slope
    return LevelResult(sigma_target_pa, "tangent", state, modulus, exponent, mesh=info,
                       seconds=time.perf_counter() - start)


def next_approach_guess(level: LevelResult, next_target_pa: float, radius_m: float, young_pa: float,
                        poisson: float) -> float:
    """Aim the next level: carry this level's FEM/Hertz approach ratio over to the next target."""
    needed = level.wall_approach_m * (level.sigma_target_pa / level.effective_stress_pa) ** (
        1.0 / level.local_stress_exponent)
    ratio = needed / level.mesh["hertz_approach_m"]
    return ratio * hertz_approach(next_target_pa, radius_m, young_pa, poisson)
