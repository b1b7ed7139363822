"""Build the YADE scene a run asks for, from one recipe per packing category and boundary.

Only the engines the case needs are added (tests check the lists):

* single grain: ForceResetter, InsertionSortCollider, InteractionLoop (Box-Sphere geometry only),
  the law's tangent hook (non-Hertz laws), TriaxialStressController, NewtonIntegrator. Time step from the
  stiffest wall contact of the highest level.
* lattices (simple_cubic, fcc): ForceResetter, InteractionLoop, the tangent hook (non-Hertz laws),
  TriaxialStressController, NewtonIntegrator. No collider: the lattice bonds and wall contacts are created
  once, explicitly, and kept at zero force by ``neverErase``. Fixed time step sqrt(m / 6 k_pair) at the
  highest stress.
* random packings: + InsertionSortCollider (contacts open and close) and GlobalStiffnessTimeStepper
  (stiffness-based step; density scaling optional, off by default); no tangent hook (its interaction
  handles would go stale when the collider deletes contacts: the servo then sees YADE's Hertz tangent of
  the imposed force, which only changes its gain). Compacted before the first level
  (:mod:`yade_scripts.preparation`).
* friction > 0 only: free rotations and Coulomb friction on grain contacts (walls stay frictionless);
  frictionless grains have rotations blocked. Never gravity.

Periodic cell (``packing.boundary = "periodic"``, :mod:`yade_scripts.cell`): no walls and no
TriaxialStressController. Lattices: ForceResetter, InsertionSortCollider (periodic: it finds the contacts with the
images), InteractionLoop, PeriTriaxController, NewtonIntegrator, a fixed step as in the walls. Random packings: the
same with GlobalStiffnessTimeStepper before the controller, compacted by radius growth in the fixed cell. No tangent
hook (it only gives the walls' servo the law's wall tangents).

Every time step is also scaled by ``numerics.timestep_factor``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from yade import O, utils
from yade.wrapper import ForceResetter, FrictMat, GlobalStiffnessTimeStepper, TriaxialStressController

from analysis.cases import Run
from analysis.contact.law import ContactLaw
from yade_scripts import cell, enthalpy_states, preparation
from yade_scripts.grains import GrainSet, build_grains
from yade_scripts.law_adapter import SELF_CONSISTENT_CHANGE, LawAdapter
from yade_scripts.progress import Progress
from yade_scripts.scene import (COMPACTION_WALL_STEP, LOADING_WALL_STEP, RANDOM_SELF_CONSISTENT_CHANGE,
                                WALL_STIFFNESS_RATIO, EquilibriumTest, Scene, collider, interaction_loop,
                                largest_force_exponent, law_hooks, light_contact_hooks, make_law_adapter,
                                newton_integrator, pair_contact_timestep, servo_stress_damping, servo_update_interval,
                                set_friction, stiffness_timestepper, stress_servo, wall_boxes, wall_contact_timestep)



@dataclass(frozen=True)
class Recipe:
    """What a scene of one packing category in one boundary is made of."""

    rigid_walls: bool  # walls of their own rigid material (else the grains' material: one grain)
    collider: bool  # contacts open and close (else a fixed, explicitly created network or one grain)
    explicit_contacts: bool  # create the lattice's bonds and wall contacts once
    tangent_hook: bool  # the per-step hook giving the servo the law's wall tangents (non-Hertz laws)
    stiffness_timestepper: bool  # GlobalStiffnessTimeStepper (else a fixed step)
    law_following_servo: bool  # servo gain and update interval follow the law's force exponent
    compaction: bool  # compact a gas before the first level
    equilibrium: str  # "single_grain" or "assembly": which EquilibriumTest (equilibrium_test)
    lateral_fixed_point_change: float  # where the lateral-extension fixed point of an update stops
    light_contact_hook: bool = False  # lateral extension: the light contacts get the law every step (random packings)
    periodic: bool = False  # YADE's periodic cell under PeriTriaxController, no walls (build_periodic_scene)


RECIPES: dict[tuple[str, str], Recipe] = {
    ("single_grain", "walls"): Recipe(rigid_walls=False, collider=True, explicit_contacts=False, tangent_hook=True,
                                      stiffness_timestepper=False, law_following_servo=False, compaction=False,
                                      equilibrium="single_grain", lateral_fixed_point_change=SELF_CONSISTENT_CHANGE),
    ("lattice", "walls"): Recipe(rigid_walls=True, collider=False, explicit_contacts=True, tangent_hook=True,
                                 stiffness_timestepper=False, law_following_servo=True, compaction=False,
                                 equilibrium="assembly", lateral_fixed_point_change=SELF_CONSISTENT_CHANGE),
    ("random", "walls"): Recipe(rigid_walls=True, collider=True, explicit_contacts=False, tangent_hook=False,
                                stiffness_timestepper=True, law_following_servo=True, compaction=True,
                                equilibrium="assembly", lateral_fixed_point_change=RANDOM_SELF_CONSISTENT_CHANGE,
                                light_contact_hook=True),
    ("lattice", "periodic"): Recipe(rigid_walls=False, collider=True, explicit_contacts=False, tangent_hook=False,
                                    stiffness_timestepper=False, law_following_servo=False, compaction=False,
                                    equilibrium="assembly", lateral_fixed_point_change=SELF_CONSISTENT_CHANGE,
                                    periodic=True),
    ("random", "periodic"): Recipe(rigid_walls=False, collider=True, explicit_contacts=False, tangent_hook=False,
                                   stiffness_timestepper=True, law_following_servo=False, compaction=True,
                                   equilibrium="assembly", lateral_fixed_point_change=RANDOM_SELF_CONSISTENT_CHANGE,
                                   periodic=True, light_contact_hook=True),
}


def light_contact_ratio(run: Run, recipe: Recipe, law: ContactLaw, force_offsets: bool) -> float:
    """numerics.light_contact_ratio where the scene has light contacts to re-impose (a lateral-extension law in the
    two-constant form, in a random packing), else 0 (no hook)."""
    if not (recipe.light_contact_hook and law.lateral_extension and force_offsets):
        return 0.0
    return run.numerics.light_contact_ratio


def uses_force_offsets(law: ContactLaw, assembly: bool) -> bool:
    """Assemblies impose every non-Hertz law in the two-constant form (force and tangent of the law at each
    update, LawAdapter.force_offset); stock Hertz is exact in YADE, and one grain's six equal wall contacts
    follow the law closely enough with kno alone."""
    return assembly and not law.is_stock_hertz


def recipe_of(run: Run) -> Recipe:
    """The recipe of the run's packing category and ``packing.boundary`` (one grain: walls)."""
    return RECIPES[(run.kind.category, run.config["packing"].get("boundary", "walls"))]


def equilibrium_test(run: Run, recipe: Recipe) -> EquilibriumTest:
    """One grain: wall stresses and the largest contact's law residual. Assemblies: also YADE's unbalanced force,
    the force-weighted law residual at ``packing.law_residual_tolerance``, and probe repeats."""
    if recipe.equilibrium == "single_grain":
        return EquilibriumTest(unbalanced_force_tolerance=None, law_residual_tolerance=0.0,
                               weighted_law_residual=False, reupdate_new_contacts=False, probe_repeat_tolerance=0.0,
                               wall_speed_per_level=True)
    packing = run.packing
    return EquilibriumTest(unbalanced_force_tolerance=packing.unbalanced_force_tolerance,
                           law_residual_tolerance=packing.law_residual_tolerance, weighted_law_residual=True,
                           reupdate_new_contacts=True, probe_repeat_tolerance=packing.probe_repeat_tolerance,
                           wall_speed_per_level=False)


def materials(run: Run, recipe: Recipe) -> tuple[int, int]:
    """(grain material, wall material) ids. Assemblies' walls are rigid (Young's modulus WALL_STIFFNESS_RATIO x
    the grains', nu = 0) and frictionless: the adapter imposes the rigid-wall law anyway, but a wall contact that
    forms between two law updates starts with Ip2's default, 2^-0.5 = 0.71 of the law's force with rigid walls
    against 2^-1.5 = 0.35 with grain-like ones, whose jump at the next update pumps energy into grains
    flickering at a wall."""
    material = run.material
    grain = O.materials.append(FrictMat(young=run.young_modulus_pa, poisson=material.poisson_ratio,
                                        density=material.density_kg_m3,
                                        frictionAngle=math.radians(run.packing.preparation_friction_deg)))
    if not recipe.rigid_walls:
        return grain, grain
    wall = O.materials.append(FrictMat(young=WALL_STIFFNESS_RATIO * run.young_modulus_pa, poisson=0.0,
                                       density=material.density_kg_m3, frictionAngle=0.0))
    return grain, wall


def fixed_timestep(run: Run, recipe: Recipe, law: ContactLaw, grains: GrainSet) -> float:
    """The step before ``numerics.timestep_factor``: one grain, its stiffest wall contact; lattices, the pair
    contact of the highest level (12 contacts per grain at most: the factor 6 of pair_contact_timestep is a
    margin); random packings, the pair contact of the lowest level, which the stiffness-based stepper then
    lowers as contacts stiffen."""
    if recipe.equilibrium == "single_grain":
        return wall_contact_timestep(run, law, grains.radii_m)
    stress = run.lowest_stress_pa if recipe.stiffness_timestepper else run.highest_stress_pa
    return pair_contact_timestep(run, grains.radii_m, stress)


def servo_and_stepper(run: Run, recipe: Recipe, law: ContactLaw, grains: GrainSet, wall_ids: list[int],
                      start_dt: float) -> tuple[TriaxialStressController, GlobalStiffnessTimeStepper | None]:
    """The stress servo and, for random packings, the stiffness-based time stepper.

    One grain: the case's wall-speed cap (each level lowers it, loading.servo_speed_limit) and its servo
    damping as it is. Assemblies: walls travel COMPACTION_WALL_STEP R per step to start with, and the
    servo's damping and update interval follow the law's largest force exponent (scene.servo_stress_damping).
    """
    half_thickness = float(np.max(grains.radii_m))
    if not recipe.law_following_servo:
        return stress_servo(wall_ids, half_thickness, run.numerics.servo_max_velocity_m_s,
                            run.numerics.servo_stress_damping, update_interval=1), None
    exponent = largest_force_exponent(law, grains.radii_m, run.lowest_stress_pa, run.highest_stress_pa)
    servo = stress_servo(wall_ids, half_thickness, COMPACTION_WALL_STEP * float(np.mean(grains.radii_m)) / start_dt,
                         servo_stress_damping(run.numerics.servo_stress_damping, exponent),
                         servo_update_interval(exponent))
    stepper = stiffness_timestepper(exponent, start_dt, run.packing.density_scaling) \
        if recipe.stiffness_timestepper else None
    return servo, stepper


def engines(run: Run, recipe: Recipe, adapter: LawAdapter, grain_count: int, servo: TriaxialStressController,
            stepper: GlobalStiffnessTimeStepper | None) -> list:
    """The engine list, in YADE's order: reset forces, (collide), interact, (hooks), (time step), servo, integrate."""
    loop = interaction_loop(sphere_pairs=grain_count > 1, never_erase=recipe.explicit_contacts,
                            include_adhesion=adapter.force_offsets)
    hooks = (law_hooks(adapter) if recipe.tangent_hook else []) + light_contact_hooks(
        adapter, run.numerics.light_contact_period)
    return [ForceResetter(), *([collider()] if recipe.collider else []), loop, *hooks,
            *([stepper] if stepper is not None else []), servo, newton_integrator(run.numerics.damping)]


def build_periodic_scene(run: Run, recipe: Recipe, progress: Progress) -> Scene:
    """Reset YADE and build the periodic-cell scene of ``run`` (:mod:`yade_scripts.cell`); random packings come back
    compacted by radius growth in the fixed cell, the controller's goal still unset."""
    O.reset()
    O.periodic = True
    law = run.contact_law()
    grains = cell.periodic_grains(run.packing)
    side = 2.0 * grains.box_half_size_m
    O.cell.setBox(float(side[0]), float(side[1]), float(side[2]))
    grain_material, wall_material = materials(run, recipe)
    grain_ids = [O.bodies.append(utils.sphere(tuple(centre), float(radius), material=grain_material))
                 for centre, radius in zip(grains.centres_m, grains.radii_m)]
    offsets = uses_force_offsets(law, True)
    adapter = make_law_adapter(law, grain_ids, grains.radii_m, [], force_offsets=offsets,
                               tangent_servo=False, self_consistent_change=recipe.lateral_fixed_point_change,
                               proportional_loading_tangent=run.numerics.lateral_extension_tangent ==
                               "proportional_loading",
                               light_contact_ratio=light_contact_ratio(run, recipe, law, offsets))
    start_dt = fixed_timestep(run, recipe, law, grains)
    controller = cell.cell_controller(float(sum(O.bodies[body].state.mass for body in grain_ids)))
    stepper = None
    if recipe.stiffness_timestepper:
        exponent = largest_force_exponent(law, grains.radii_m, run.lowest_stress_pa, run.highest_stress_pa)
        stepper = stiffness_timestepper(exponent, start_dt, run.packing.density_scaling)
    loop = interaction_loop(sphere_pairs=True, never_erase=False, include_adhesion=adapter.force_offsets)
    O.engines = [ForceResetter(), cell.periodic_collider(not recipe.compaction, float(np.max(grains.radii_m))), loop,
                 *light_contact_hooks(adapter, run.numerics.light_contact_period),
                 *([stepper] if stepper is not None else []), controller, newton_integrator(run.numerics.damping)]
    O.dt = start_dt * run.numerics.timestep_factor
    scene = Scene(run, law, grain_ids, [], 0.0, controller, adapter, float(np.max(grains.radii_m)),
                  equilibrium_test(run, recipe), radii_m=grains.radii_m, radius_by_body=adapter.radius_by_body,
                  grain_material=grain_material, wall_material=wall_material, timestepper=stepper,
                  grain_index={body: index for index, body in enumerate(grain_ids)}, progress=progress)
    set_friction(scene, run.packing.preparation_friction_deg if recipe.compaction else run.packing.friction_deg)
    if recipe.compaction:
        stress = run.packing.preparation_stress_pa or run.lowest_stress_pa
        grown_law = preparation.preparation_contact_law(scene)
        with cell.preparation_law(scene, grown_law):
            compact = enthalpy_states.minimise_gas if run.packing.compaction == "enthalpy_minimisation" \
                else cell.grow_to_stress
            scene.preparation = compact(scene, stress)
        if run.packing.replica:
            scene.preparation["replica_displacement_m"] = preparation.displace_replica(scene, grown_law, stress)
        set_friction(scene, run.packing.friction_deg)
    cell.cap_strain_rate(scene)
    return scene


def build_scene(run: Run, progress: Progress | None = None) -> Scene:
    """Reset YADE and build the scene of ``run``; random packings come back compacted (``progress`` says how the
    preparation goes)."""
    recipe = recipe_of(run)
    if recipe.periodic:
        return build_periodic_scene(run, recipe, progress or Progress())
    O.reset()
    law = run.contact_law()
    grains = build_grains(run.packing)
    grain_material, wall_material = materials(run, recipe)
    grain_ids = [O.bodies.append(utils.sphere(tuple(centre), float(radius), material=grain_material))
                 for centre, radius in zip(grains.centres_m, grains.radii_m)]
    half_thickness = float(np.max(grains.radii_m))
    wall_ids = wall_boxes(grains.box_half_size_m, half_thickness, wall_material)
    assembly = run.kind.is_assembly
    offsets = uses_force_offsets(law, assembly)
    adapter = make_law_adapter(law, grain_ids, grains.radii_m, wall_ids,
                               force_offsets=offsets, tangent_servo=recipe.tangent_hook,
                               self_consistent_change=recipe.lateral_fixed_point_change,
                               proportional_loading_tangent=assembly and
                               run.numerics.lateral_extension_tangent == "proportional_loading",
                               light_contact_ratio=light_contact_ratio(run, recipe, law, offsets))
    start_dt = fixed_timestep(run, recipe, law, grains)
    servo, stepper = servo_and_stepper(run, recipe, law, grains, wall_ids, start_dt)
    O.engines = engines(run, recipe, adapter, len(grain_ids), servo, stepper)
    O.dt = start_dt * run.numerics.timestep_factor
    scene = Scene(run, law, grain_ids, wall_ids, half_thickness, servo, adapter, float(np.max(grains.radii_m)),
                  equilibrium_test(run, recipe), radii_m=grains.radii_m, radius_by_body=adapter.radius_by_body,
                  grain_material=grain_material, wall_material=wall_material, timestepper=stepper,
                  grain_index={body: index for index, body in enumerate(grain_ids)}, progress=progress or Progress())
    if recipe.explicit_contacts:
        for grain_a, grain_b in grains.bonds:
            utils.createInteraction(grain_ids[grain_a], grain_ids[grain_b])
        for grain, wall in grains.wall_contacts:
            utils.createInteraction(wall_ids[wall], grain_ids[grain])
    set_friction(scene, run.packing.preparation_friction_deg if recipe.compaction else run.packing.friction_deg)
    if recipe.compaction:
        stress = run.packing.preparation_stress_pa or run.lowest_stress_pa
        grown_law = preparation.preparation_contact_law(scene)
        with preparation.preparation_law(scene):
            preparation.compact(scene, stress)
        if run.packing.replica:
            scene.preparation["replica_displacement_m"] = preparation.displace_replica(scene, grown_law, stress)
        set_friction(scene, run.packing.friction_deg)
    if recipe.law_following_servo:
        servo.max_vel = LOADING_WALL_STEP * float(np.mean(grains.radii_m)) / O.dt
    return scene
