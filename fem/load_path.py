"""Isotropic compression of the octant along one load path on one mesh (the paper's single mesh; a rate material's
only way to be solved).

The study (fem.run without ``--one-mesh``) meshes every level afresh for its own Hertz contact radius and solves it
from the last level's solution scaled. The paper's Abaqus model (thesis §6.1-6.2, App. B) uses one mesh for every
level and reaches them by increments (*Static, General with NLGEOM); a rate (hypoelastic) material such as Abaqus'
*Elastic under NLGEOM (core.jaumann_cauchy_stress) needs exactly that, because its stress depends on the path.

Here one octant mesh serves one stress range: element size a_low/N at the contacts (a_low the Hertz contact
radius at the range's lowest stress, N = ``elements_per_contact_radius``), uniform over a zone of
ZONE_MARGIN x a_high (the Hertz radius at its highest stress), then graded to the far size. The path starts from
rest at LEAD_IN_START_FRACTION of the range's lowest stress and climbs by LEAD_IN_STEPS geometric steps to its
first level; every state of the lead-in and every level is reached from the one before in ``substeps``
geometric steps of the approach. Each
converged step is committed (OctantModel.commit); one that does not converge is retried from the last committed
state as two half steps (at most CUTBACKS times nested), as Abaqus' automatic increments cut back, and a target
no cutback reaches is aimed slightly further (AIM_NUDGE). Each target is aimed with the last state's
approach-to-Hertz ratio, as the study aims its levels. K0 at a level is the exact tangent of the discrete
(incremental) problem there, as in the study.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator

import numpy as np

import fem  # noqa: F401  (form cache directory)
from analysis.contact.hertz import young_modulus
from fem import core, isotropic, mesh as fmesh

ZONE_MARGIN = 1.25  # the uniform fine zone reaches 1.25 Hertz contact radii at the range's highest stress
# The path's first state, solved from rest, at this fraction of the range's lowest stress: there the contact spans
# ~2 elements of a mesh sized for the range (lower, Newton cycles between contact sets inside one element), and
# the strain is ~0.5 % at 5 MPa, so the first increment's share of the rate form's step error is small.
LEAD_IN_START_FRACTION = 0.1
LEAD_IN_STEPS = 6  # geometric steps in stress from there to the range's first level
CUTBACKS = 3  # an increment that does not converge is retried as two halves, at most this many times nested
# Newton can cycle between contact sets at one particular approach (a quadrature point at the contact edge), which
# no cutback escapes: the step is then aimed AIM_NUDGE further, at most AIM_NUDGES times.
AIM_NUDGE = 2.0e-3
AIM_NUDGES = 2


def range_mesh_spec(radius_m: float, young_pa: float, poisson: float, sigma_low_pa: float, sigma_high_pa: float,
                    elements_per_contact_radius: float, far_size_fraction: float) -> fmesh.MeshSpec:
    """One mesh for a stress range: size a(sigma_low)/N over a zone of ZONE_MARGIN a(sigma_high), a = sqrt(R delta)
    the Hertz contact radius of the single grain at that stress."""
    low = math.sqrt(radius_m * isotropic.hertz_approach(sigma_low_pa, radius_m, young_pa, poisson))
    high = math.sqrt(radius_m * isotropic.hertz_approach(sigma_high_pa, radius_m, young_pa, poisson))
    far = far_size_fraction * radius_m
    return fmesh.MeshSpec(radius_m, min(low / elements_per_contact_radius, far), ZONE_MARGIN * high, far)


def lead_in_stresses_pa(first_level_pa: float) -> list[float]:
    """The path's states below the range's first level: LEAD_IN_STEPS geometric steps from LEAD_IN_START_FRACTION
    of it."""
    return list(np.geomspace(LEAD_IN_START_FRACTION * first_level_pa, first_level_pa, LEAD_IN_STEPS + 1)[:-1])


def solve_increment(model: isotropic.OctantModel, end_m: float, force_scale_n: float,
                    cutbacks: int = CUTBACKS) -> tuple[isotropic.ProbeState, int]:
    """Move the plates from the last committed approach to ``end_m`` and commit; if Newton fails, go back to the
    committed state and take two half steps (geometric), ``cutbacks`` more times at most (then raise, back at the
    last committed state). Returns the end state and the Newton iterations spent (a failed attempt counted as
    NEWTON_MAX_ITERATIONS)."""
    start_m = model.committed_approach
    try:
        state = model.solve(end_m, force_scale_n)
    except RuntimeError:
        model.restore_committed()
        if cutbacks <= 0 or start_m <= 0:
            raise
        _, spent_first = solve_increment(model, math.sqrt(start_m * end_m), force_scale_n, cutbacks - 1)
        state, spent = solve_increment(model, end_m, force_scale_n, cutbacks - 1)
        state.newton_iterations = spent_first + spent + core.NEWTON_MAX_ITERATIONS
        return state, state.newton_iterations
    model.commit()
    return state, state.newton_iterations


def run_range(radius_m: float, shear_pa: float, poisson: float, levels_pa: list[float],
              elements_per_contact_radius: float = fmesh.ELEMENTS_PER_CONTACT_RADIUS,
              far_size_fraction: float = fmesh.FAR_SIZE_FRACTION, substeps: int = 1,
              penalty_factor: float = core.PENALTY_FACTOR,
              log: Callable[[str], None] = print) -> Iterator[isotropic.LevelResult]:
    """Every level of one range along one load path on one mesh (module docstring), yielded in order. A step that
    does not converge raises RuntimeError: a path cannot skip a state."""
    young = float(young_modulus(shear_pa, poisson))
    spec = range_mesh_spec(radius_m, young, poisson, min(levels_pa), max(levels_pa), elements_per_contact_radius,
                           far_size_fraction)
    model = isotropic.OctantModel(radius_m, shear_pa, poisson, spec, penalty_factor)
    info = model.mesh_info()
    info["one_mesh"] = True
    log(f"one mesh for {min(levels_pa):.3g}-{max(levels_pa):.3g} Pa: {info['cells']} cells, {info['dofs']} dofs")
    ratio, approach = 1.0, 0.0  # the last state's approach over the Hertz grain's at its stress

    def step_to(target_pa: float, steps: int) -> tuple[isotropic.ProbeState, float]:
        nonlocal ratio, approach
        aim = ratio * isotropic.hertz_approach(target_pa, radius_m, young, poisson)
        values = list(np.geomspace(approach, aim, steps + 1)[1:]) if approach > 0 else [aim]
        state, iterations = None, 0
        for nudge in range(AIM_NUDGES + 1):
            try:
                for value in values:
                    state, spent = solve_increment(model, float(value), target_pa * radius_m ** 2)
                    iterations += spent
                break
            except RuntimeError:
                if nudge == AIM_NUDGES:
                    raise
                aim *= 1.0 + AIM_NUDGE  # an aim, not a constraint: the fit takes the stress reached
                values = [aim]
                log(f"  no convergence toward {target_pa:.4g} Pa: aiming {AIM_NUDGE:.0e} further")
        approach = state.approach_m
        ratio = approach / isotropic.hertz_approach(state.effective_stress_pa, radius_m, young, poisson)
        return state, iterations

    for stress in lead_in_stresses_pa(min(levels_pa)):
        state, _ = step_to(stress, substeps)
        log(f"  lead-in sigma' {state.effective_stress_pa:.4e} Pa")
    for target in levels_pa:
        start = time.perf_counter()
        state, iterations = step_to(target, substeps)
        slope = model.force_slope()
        modulus = isotropic.tangent_bulk_modulus(state.wall_force_n, slope, radius_m, state.approach_m)
        exponent = isotropic.tangent_stress_exponent(state.wall_force_n, slope, radius_m, state.approach_m)
        state.newton_iterations = iterations
        level_info = {**info, "hertz_approach_m": isotropic.hertz_approach(target, radius_m, young, poisson),
                      "force_slope_n_m": slope, "substeps": substeps}
        level_info["hertz_contact_radius_m"] = math.sqrt(radius_m * level_info["hertz_approach_m"])
        yield isotropic.LevelResult(target, "tangent", state, modulus, exponent, mesh=level_info,
                                    seconds=time.perf_counter() - start)
