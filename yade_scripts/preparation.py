"""Prepare a random packing: compact the makeCloud gas to a jammed state at the preparation stress.

Compaction can run under another law than the case's (``packing.preparation_law = "hertz"``: every law
then starts from the same packing of a seed, so exponents of different laws compare pairwise);
:func:`preparation_law` swaps the scene's law and adapter for the compaction and restores them after.
"""
from __future__ import annotations

import time
from contextlib import contextmanager
from typing import Iterator

import numpy as np
from yade import O, utils

from analysis.contact.law import ContactLaw, make_law, pair_overlap_at_stress
from analysis.fabric import sphere_volume
from analysis.replicas import replica_displacements_m
from yade_scripts import enthalpy_states, growth, loading
from yade_scripts.law_adapter import LawAdapter
from yade_scripts.scene import (COMPACTION_WALL_STEP, Scene, apply_law_settings, match_new_contact_stiffness,
                                pair_contact_timestep)

GROWTH_RATE = 2e-3  # radius multiplier - 1 per radius-control step (a tenth of it once the stress is near)
GROWTH_FINAL_OVERLAP_FRACTION = 0.55  # ... and at most this x the goal's pair overlap / R (final_growth_rate)


def preparation_contact_law(scene: Scene) -> ContactLaw:
    """The law the gas is compacted under: Hertz with the case's constants, or the case's own law (also when
    that is stock Hertz already)."""
    if scene.run.packing.preparation_law == "hertz" and not scene.law.is_stock_hertz:
        return make_law({"base": "hertz"}, scene.run.young_modulus_pa, scene.run.material.poisson_ratio)
    return scene.law


@contextmanager
def preparation_law(scene: Scene) -> Iterator[None]:
    """Compact under :func:`preparation_contact_law`: inside the block the scene's law, adapter, servo and time
    step are the preparation law's (the same steps as the Hertz run of the same seed); on leaving, the case's
    law and adapter are back and the servo and stepper follow it again (stepper capped at its first step)."""
    case_law, case_adapter = scene.law, scene.adapter
    stepper = scene.timestepper
    loading_cap = stepper.maxDt
    law = preparation_contact_law(scene)
    if law is not case_law:
        scene.law = law
        # same radius arrays: the growth rescaling must reach the case's adapter too
        scene.adapter = LawAdapter(law, scene.wall_ids, case_adapter.radius_by_body,
                                   case_adapter.deformable_by_body)
        apply_law_settings(scene, law)
        stepper.defaultDt = stepper.maxDt = stepper.targetDt = pair_contact_timestep(scene.run, scene.radii_m,
                                                                                    scene.run.lowest_stress_pa, law)
        O.dt = stepper.defaultDt * scene.run.numerics.timestep_factor
        scene.servo.max_vel = COMPACTION_WALL_STEP * float(np.mean(scene.radii_m)) / stepper.defaultDt
    try:
        yield
    finally:
        scene.law, scene.adapter = case_law, case_adapter
        apply_law_settings(scene, case_law)
        stepper.maxDt = loading_cap


def compact(scene: Scene, stress_pa: float) -> None:
    """Bring the makeCloud gas to a jammed packing at ``stress_pa`` (method ``packing.compaction``).

    * ``walls``: the six servo walls push the gas in (slow: a frictionless packing keeps creeping denser
      long after the walls carry the stress);
    * ``growth``: walls fixed, all radii grow by a common factor (TriaxialStressController's
      internalCompaction) until the mean wall stress reaches ``stress_pa``; then the whole scene (centres,
      radii, walls) is scaled back by the inverse factor so the mean radius is the case's R again. For any
      law whose force depends on overlap/R only through sigma-invariant ratios (Hertz, Tatara, lateral
      extension: F/R^2 is a function of delta/R) the scaling leaves every contact stress, hence the wall
      stress, unchanged; all interactions are re-created so YADE's kno and the law use the new radii.
    * ``enthalpy_minimisation``: :func:`yade_scripts.enthalpy_states.minimise_gas`.
    With ``walls`` they servo to ``stress_pa`` at a loose tolerance (1e-2); after growth the first level's
    equilibrium starts at once (a loose intermediate equilibrium only repeated the creep of the packing).
    """
    started = time.perf_counter()
    packing = scene.run.packing
    growth_steps, steps = 0, 0
    if packing.compaction == "enthalpy_minimisation":
        scene.preparation = enthalpy_states.minimise_gas(scene, stress_pa)
        return
    if packing.compaction == "growth":
        growth_steps = grow_to_stress(scene, stress_pa)  # the first level's equilibrium follows directly
    else:
        steps = loading.equilibrate(scene, stress_pa, tolerance=1e-2, unbalanced_tolerance=1e-2).steps
    scene.preparation = {"compaction": packing.compaction, "growth_steps": growth_steps,
                         "compaction_steps": steps + growth_steps,
                         "compaction_seconds": time.perf_counter() - started, "preparation_stress_pa": stress_pa,
                         "preparation_friction_deg": packing.preparation_friction_deg,
                         "porosity_after_compaction": float(scene.servo.porosity)}


def final_growth_rate(scene: Scene, stress_pa: float) -> float:
    """Radius multiplier - 1 per radius-control step once the goal has been passed: GROWTH_RATE / 10, capped at
    GROWTH_FINAL_OVERLAP_FRACTION x the goal's pair overlap / R. TriaxialStressController then multiplies the radii by
    1 + (goal - stress) / goal x this every control step (10 steps); a step near the contacts' whole overlap empties
    and refills them in turn: graded N = 300 at 10 kPa (delta / R = 1.1e-4 against the uncapped 2e-4) oscillated
    with the stress 58 % above the goal and an unbalanced force of ~1 for 740 k steps. The cap binds only below
    ~100 kPa (delta / R >= 3.8e-4 there for nu <= 0.49; 0.55 x 3.8e-4 > 2e-4), so the packings of every case
    whose first level is 100 kPa or more are the ones they were."""
    radius = float(np.mean(scene.radii_m))
    overlap_ratio = pair_overlap_at_stress(scene.law, stress_pa, radius) / radius
    return min(GROWTH_RATE / 10.0, GROWTH_FINAL_OVERLAP_FRACTION * overlap_ratio)


def grow_to_stress(scene: Scene, stress_pa: float) -> int:
    """Radius growth in the fixed box to ``stress_pa`` (mean wall stress), then rescale to the nominal radii."""
    servo = scene.servo
    nominal_mean = float(np.mean(scene.radii_m))
    loading.set_servo_goal(scene, stress_pa)
    match_new_contact_stiffness(scene, stress_pa)
    servo.internalCompaction = True
    servo.maxMultiplier = 1.0 + GROWTH_RATE
    servo.finalMaxMultiplier = 1.0 + final_growth_rate(scene, stress_pa)
    steps = 0
    interval = 100
    limit = scene.run.numerics.max_steps_per_level
    while steps < limit:
        for _ in range(interval):  # O.step() from Python: O.run(n, True) costs ~40 ms a call
            O.step()
        steps += interval
        scene.adapter.update()
        scene.progress.every(lambda: f"preparing {len(scene.grain_ids)} grains: wall stress {-servo.meanStress:.3g} "
                                     f"of {stress_pa:.3g} Pa, {growth.contacts_per_grain(len(scene.grain_ids)):.1f} "
                                     f"contacts per grain, {steps} steps")
        if abs(servo.meanStress / -stress_pa - 1.0) < 0.05 and utils.unbalancedForce() < 0.05 \
                and growth.jammed(len(scene.grain_ids)):
            break
    else:
        raise RuntimeError(f"radius growth did not reach {stress_pa:g} Pa in {limit} steps")
    servo.internalCompaction = False
    radii = np.array([O.bodies[body].shape.radius for body in scene.grain_ids])
    scale = nominal_mean / float(np.mean(radii))
    density = scene.run.material.density_kg_m3
    for body in scene.grain_ids:
        state = O.bodies[body].state
        state.pos = state.pos * scale
        state.vel = state.vel * 0.0
        state.angVel = state.angVel * 0.0
    thickness = scene.wall_half_thickness_m
    for index, body in enumerate(scene.wall_ids):  # scale the inner faces, keep the wall thickness
        axis, sign = index // 2, (-1.0 if index % 2 == 0 else 1.0)
        state = O.bodies[body].state
        position = list(state.pos)
        position[axis] = sign * ((abs(position[axis]) - thickness) * scale + thickness)
        state.pos = tuple(position)
        state.vel = state.vel * 0.0
    for body, radius in zip(scene.grain_ids, radii * scale):
        b = O.bodies[body]
        b.shape.radius = float(radius)
        b.state.mass = density * sphere_volume([radius])
        b.state.inertia = (0.4 * b.state.mass * radius ** 2,) * 3
    scene.radii_m[:] = radii * scale
    scene.radius_by_body[scene.grain_ids] = radii * scale
    scene.radius_m = float(np.max(radii * scale))
    O.interactions.clear()
    servo.updatePorosity = True
    return steps


def displace_replica(scene: Scene, grown_law: ContactLaw, stress_pa: float) -> float:
    """``packing.replica`` r >= 1: every grain centre of the prepared packing moved by
    :func:`analysis.replicas.replica_displacements_m` (the grown law's pair overlap at ``stress_pa`` sets the size,
    so all laws of a seed get the same field), velocities zeroed. Works in walls and in the periodic cell (a centre
    may leave the cell; YADE wraps it). Returns the displacements' standard deviation [m] for the sidecar."""
    radius = float(np.mean(scene.radii_m))
    overlap = pair_overlap_at_stress(grown_law, stress_pa, radius)
    displacements = replica_displacements_m(len(scene.grain_ids), scene.run.packing.replica, overlap)
    for body, step in zip(scene.grain_ids, displacements):
        state = O.bodies[body].state
        state.pos = state.pos + tuple(float(x) for x in step)
        state.vel = state.vel * 0.0
        state.angVel = state.angVel * 0.0
    return float(np.std(displacements))
