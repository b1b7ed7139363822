"""The YADE scene and its parts: walls, engines, the stress servo, the law adapter and the settings that
follow the contact law.

The law's overlap->force kernel is never written here: wall and custom-law stiffnesses come from
:mod:`analysis.contact` through :class:`LawAdapter`. Which parts a scene gets is decided by its build
recipe (:mod:`yade_scripts.build`); the constructors here take what the recipe chose.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from yade import O, utils
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, GlobalStiffnessTimeStepper,
                          Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                          Ip2_FrictMat_FrictMat_MindlinPhys, Law2_ScGeom_MindlinPhys_Mindlin, NewtonIntegrator,
                          PyRunner, TriaxialStressController)

import __main__
from analysis.cases import Run
from analysis.contact.law import ContactLaw
from analysis.fabric import sphere_volume
from analysis.packing_kinds import PackingKind
from analysis.stiffness_matrix import TangentModuli
from yade_scripts.law_adapter import LawAdapter
from yade_scripts.progress import Progress

# Wall order follows the axes: (left, right) = -x/+x, (bottom, top) = -y/+y, (back, front) = -z/+z.
WALL_NAMES = ("left", "right", "bottom", "top", "back", "front")

# Servo and integration settings of assemblies, chosen from the measurements in
# benchmarks/results/packing_performance_notes.md. Fixed here (not read from the environment), so a run
# cannot depend on settings its sidecar does not record.
WALL_STIFFNESS_RATIO = 1e4  # wall Young's modulus / grain Young's modulus: rigid walls
SAFETY = 0.8  # GlobalStiffnessTimeStepper safety coefficient for Hertz (YADE's default)
TIMESTEP_UPDATE_INTERVAL = 100  # steps between GlobalStiffnessTimeStepper updates (it lowers dt at once,
                                # raises it by 5 % at most per update)
SERVO_UPDATE_INTERVAL = 10  # steps between the servo's stress and stiffness updates (Hertz-like laws)
STEEP_LAW_EXPONENT = 1.6  # laws steeper than this somewhere (rough surfaces) get the servo updated every step:
                          # every 10 steps it hunts around the goal
COMPACTION_WALL_STEP = 1e-3  # wall travel per step / R while a gas is compacted
LOADING_WALL_STEP = 1e-4  # same, between stress levels
RANDOM_SELF_CONSISTENT_CHANGE = 1e-9  # lateral-extension fixed point in random packings: the iterations
                                      # contract by up to ~0.5 at 100 MPa, where offsets reach a third of u


@dataclass(frozen=True)
class EquilibriumTest:
    """What an equilibrium of this scene must satisfy besides the wall-stress residual (set by its recipe)."""

    unbalanced_force_tolerance: float | None  # YADE's unbalancedForce; None: not tested (one centred grain has none)
    law_residual_tolerance: float  # > 0: looser law tolerance than the stress one (new contacts start off the law)
    weighted_law_residual: bool  # judge the force-weighted law residual (assemblies) or the largest contact's
    reupdate_new_contacts: bool  # re-impose the law and step once when contacts formed since the last update
    probe_repeat_tolerance: float  # repeat K0 probes that caught a rearrangement (0: never)
    wall_speed_per_level: bool  # cap the wall speed at each level by the level's overlap (one grain)


@dataclass
class Scene:
    """Handles the loading and recording code needs."""

    run: Run
    law: ContactLaw
    grain_ids: list[int]
    wall_ids: list[int]
    wall_half_thickness_m: float
    servo: TriaxialStressController  # PeriTriaxController in a periodic cell (yade_scripts.cell)
    adapter: LawAdapter
    radius_m: float
    equilibrium: EquilibriumTest
    radii_m: np.ndarray
    radius_by_body: np.ndarray
    grain_material: int
    wall_material: int
    timestepper: GlobalStiffnessTimeStepper | None = None
    grain_index: dict = field(default_factory=dict)  # body id -> grain index 0..n-1
    preparation: dict = field(default_factory=dict)  # what compaction did (steps, seconds, porosity)
    progress: Progress = field(default_factory=Progress)  # progress lines of the run (yade_scripts.progress)
    periodic_moduli: tuple | None = None  # (O.iter, kernel result or error) of the last periodic kernel call
    held_grains: list = field(default_factory=list)  # grains the last periodic kernel call left out (floppy modes)
    # the periodic cell's off-diagonal servo (cell.hold_cell_shear): its adapted gains (kept from level to level)
    # and the relative shear stresses of its last check (None at the start of a level)
    shear_servo_gains: np.ndarray | None = None
    shear_servo_errors: np.ndarray | None = None
    shear_servo_flips: np.ndarray | None = None  # its components' sign changes in a row
    # the tangent moduli of the last recorded level (recording.linear_moduli), from which the next level's strain
    # jump starts (numerics.level_approach); None once anything has moved the packing since (a shear probe)
    tangent_moduli: TangentModuli | None = None

    @property
    def kind(self) -> PackingKind:
        return self.run.kind

    @property
    def is_assembly(self) -> bool:
        return self.run.kind.is_assembly

    @property
    def periodic(self) -> bool:
        """A periodic cell (``packing.boundary``): no walls, ``servo`` is the cell's PeriTriaxController."""
        return self.run.config["packing"].get("boundary", "walls") == "periodic"

    def engine_names(self) -> list[str]:
        return [type(engine).__name__ for engine in O.engines]


def wall_boxes(half_size_m: np.ndarray, half_thickness_m: float, material: int) -> list[int]:
    """Six fixed boxes whose inner faces bound [-h, h]^3; each overhangs the box so corners stay closed."""
    ids = []
    reach = 2.0 * float(np.max(half_size_m)) + 2.0 * half_thickness_m
    for axis in range(3):
        for sign in (-1.0, 1.0):
            centre = [0.0, 0.0, 0.0]
            centre[axis] = sign * (half_size_m[axis] + half_thickness_m)
            extents = [reach, reach, reach]
            extents[axis] = half_thickness_m
            ids.append(O.bodies.append(utils.box(centre, extents, fixed=True, material=material)))
    return ids


def stress_servo(wall_ids: list[int], half_thickness_m: float, max_velocity_m_s: float, stress_damping: float,
                 update_interval: int) -> TriaxialStressController:
    """The isotropic stress servo on the six walls (stressMask 7: every axis stress-controlled)."""
    return TriaxialStressController(
        wall_left_id=wall_ids[0], wall_right_id=wall_ids[1], wall_bottom_id=wall_ids[2],
        wall_top_id=wall_ids[3], wall_back_id=wall_ids[4], wall_front_id=wall_ids[5],
        thickness=2.0 * half_thickness_m, internalCompaction=False, stressMask=7, max_vel=max_velocity_m_s,
        stressDamping=stress_damping, stiffnessUpdateInterval=update_interval,
        computeStressStrainInterval=update_interval)


def interaction_loop(sphere_pairs: bool, never_erase: bool, include_adhesion: bool) -> InteractionLoop:
    """Hertz-Mindlin interactions of spheres with walls (and with each other when there are several).

    ``never_erase`` keeps a lattice bond at zero overlap (force 0) instead of erasing it; ``include_adhesion``
    enables Mindlin's adhesion term, the second constant of the law adapter's two-constant contact form.
    """
    geometry = [Ig2_Box_Sphere_ScGeom()]
    if sphere_pairs:
        geometry.insert(0, Ig2_Sphere_Sphere_ScGeom())
    law2 = Law2_ScGeom_MindlinPhys_Mindlin(neverErase=never_erase, includeAdhesion=include_adhesion)
    return InteractionLoop(geometry, [Ip2_FrictMat_FrictMat_MindlinPhys()], [law2])


def collider() -> InsertionSortCollider:
    return InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()])


def stiffness_timestepper(force_exponent: float, timestep_s: float, density_scaling: bool
                          ) -> GlobalStiffnessTimeStepper:
    """YADE's stiffness-based time step, capped at ``timestep_s``, its safety scaled for the law (timestep_safety)."""
    return GlobalStiffnessTimeStepper(timestepSafetyCoefficient=timestep_safety(force_exponent),
                                      timeStepUpdateInterval=TIMESTEP_UPDATE_INTERVAL, densityScaling=density_scaling,
                                      defaultDt=timestep_s, maxDt=timestep_s, targetDt=timestep_s)


def newton_integrator(damping: float) -> NewtonIntegrator:
    """Explicit integration with non-viscous damping; never gravity."""
    return NewtonIntegrator(damping=damping, gravity=(0.0, 0.0, 0.0))


def make_law_adapter(law: ContactLaw, grain_ids: list[int], radii_m: np.ndarray, wall_ids: list[int],
                     **settings) -> LawAdapter:
    """The law adapter of a scene: grain radii by body id (walls: inf, rigid); ``settings`` as LawAdapter takes."""
    radius_by_body = np.full(len(O.bodies), np.inf)
    radius_by_body[grain_ids] = radii_m
    deformable = np.zeros(len(O.bodies), dtype=bool)
    deformable[grain_ids] = True
    return LawAdapter(law, list(wall_ids), radius_by_body, deformable, **settings)


def law_hooks(adapter: LawAdapter) -> list:
    """The law's per-step hook, only for laws that need it: a PyRunner calling one named function.

    PyRunner commands run in ``__main__``; the bound method is published there under a name that
    nothing else uses.
    """
    if not adapter.needs_tangent_servo:
        return []
    __main__.impose_wall_tangent_stiffness = adapter.impose_wall_tangent_stiffness
    return [PyRunner(command="impose_wall_tangent_stiffness()", iterPeriod=1, label="law_tangent_hook")]


def light_contact_hooks(adapter: LawAdapter, period: int = 1) -> list:
    """The light-contact hook of lateral-extension laws in random packings (LawAdapter.reimpose_light_contacts), only
    where the adapter remembers light contacts (``light_contact_ratio`` > 0); published in ``__main__`` as law_hooks
    does. It runs every ``period`` steps (numerics.light_contact_period): every step refits the light contacts to the
    coupled law at each step's overlaps, a longer period trades that for less Python per step."""
    if adapter.light_contact_ratio <= 0:
        return []
    __main__.reimpose_light_contacts = adapter.reimpose_light_contacts
    return [PyRunner(command="reimpose_light_contacts()", iterPeriod=period, label="light_contact_hook")]


def law_timestep(run: Run, law: ContactLaw, radii_m: np.ndarray, force_n: float, partner_radius_m: float,
                 contacts: float) -> float:
    """sqrt(m / (c k)) [s]: the lightest grain held by ``contacts`` contacts of the law's tangent stiffness k
    at force ``force_n`` (partner ``inf``: a rigid wall)."""
    radius = float(np.min(radii_m))
    mass = run.material.density_kg_m3 * sphere_volume([radius])
    overlap = float(law.overlap_from_force(force_n, radius, partner_radius_m))
    return math.sqrt(mass / (contacts * float(law.normal_stiffness(overlap, radius, partner_radius_m))))


def wall_contact_timestep(run: Run, law: ContactLaw, radii_m: np.ndarray) -> float:
    """sqrt(m / k) for the lightest grain at the stiffest wall contact of the highest stress level [s].

    The overlap there is estimated from the force sigma_max (1 + Delta) (2R)^2; the tangent stiffness comes
    from the law, so the step stays stable at every level of the run. Six walls act on the grain,
    two per axis: the axial stiffness is twice one contact's.
    """
    force = run.highest_stress_pa * (1.0 + run.loading.probe_relative_size) * (2.0 * float(np.max(radii_m))) ** 2
    return law_timestep(run, law, radii_m, force, np.inf, contacts=2.0)


def pair_contact_timestep(run: Run, radii: np.ndarray, stress_pa: float, law: ContactLaw | None = None) -> float:
    """sqrt(m / 6k) of the lightest grain with a pair stiffness of ``law`` (default: the case's) at contact
    force sigma (2R)^2 [s]."""
    radius = float(np.min(radii))
    force = stress_pa * (2.0 * float(np.mean(radii))) ** 2
    return law_timestep(run, law or run.contact_law(), radii, force, radius, contacts=6.0)


def set_friction(scene: Scene, friction_deg: float) -> None:
    """Set the grains' friction angle on the material and on every existing grain-grain contact;
    rotations are free only with friction (a frictionless sphere's rotation does nothing)."""
    tangent = math.tan(math.radians(friction_deg))
    O.materials[scene.grain_material].frictionAngle = math.radians(friction_deg)
    walls = set(scene.wall_ids)
    for interaction in O.interactions:
        if interaction.isReal and interaction.id1 not in walls and interaction.id2 not in walls:
            interaction.phys.tangensOfFrictionAngle = tangent
            if friction_deg == 0:
                interaction.phys.shearForce = interaction.phys.shearForce * 0.0
    for body_id in scene.grain_ids:
        state = O.bodies[body_id].state
        state.blockedDOFs = "" if friction_deg > 0 else "XYZ"
        if friction_deg == 0:
            state.angVel = state.angVel * 0.0


def largest_force_exponent(law: ContactLaw, radii_m: np.ndarray, lowest_pa: float, highest_pa: float) -> float:
    """max d ln F / d ln delta of ``law`` over the pair forces of a case: from a thousandth of the mean
    force of the lowest level (the force distribution has a long weak tail) to the highest level's."""
    mean_diameter = 2.0 * float(np.mean(radii_m))
    forces = np.geomspace(1e-3 * lowest_pa, highest_pa, 64) * mean_diameter ** 2
    radius = float(np.mean(radii_m))
    return float(np.max(law.force_exponent(forces, radius, radius)))


def servo_update_interval(force_exponent: float) -> int:
    """Steps between the servo's stress and stiffness updates: every step for steep laws (rough surfaces)."""
    return 1 if force_exponent > STEEP_LAW_EXPONENT else SERVO_UPDATE_INTERVAL


def timestep_safety(force_exponent: float) -> float:
    """GlobalStiffnessTimeStepper's safety coefficient for a law of largest force exponent e.

    The stepper takes each contact's stiffness from Mindlin's kn = 1.5 F/delta (Hertz's tangent), but the
    law's tangent is e F/delta: a rough surface at light load is up to ~3x stiffer than kn says (e ~ 4.8).
    The critical step scales as 1/sqrt(k): the safety is scaled by sqrt(1.5 / e).
    """
    return SAFETY * min(1.0, math.sqrt(1.5 / force_exponent))


def servo_stress_damping(hertz_stress_damping: float, force_exponent: float) -> float:
    """TriaxialStressController.stressDamping for a law of largest force exponent e.

    The servo moves a wall by (1 - stressDamping) x (force error / sum of the wall contacts' kn), with kn
    Hertz's tangent; a law stiffer by e/1.5 overshoots by that factor. Keeping the effective gain at
    (1 - ``hertz_stress_damping``) for Hertz gives 1 - (1 - d) x 1.5/e.
    """
    return 1.0 - (1.0 - hertz_stress_damping) * min(1.0, 1.5 / force_exponent)


def apply_law_settings(scene: Scene, law: ContactLaw) -> None:
    """Servo and time-stepper settings that follow the law (its largest force exponent): set for the
    preparation law while compacting, then for the case's law."""
    run = scene.run
    exponent = largest_force_exponent(law, scene.radii_m, run.lowest_stress_pa, run.highest_stress_pa)
    servo = scene.servo
    servo.stiffnessUpdateInterval = servo.computeStressStrainInterval = servo_update_interval(exponent)
    servo.stressDamping = servo_stress_damping(run.numerics.servo_stress_damping, exponent)
    if scene.timestepper is not None:
        scene.timestepper.timestepSafetyCoefficient = timestep_safety(exponent)


def match_new_contact_stiffness(scene: Scene, stress_pa: float) -> None:
    """Set the grains' YADE Young's modulus so that a contact created at this stress level starts with the
    law's secant stiffness: E x :meth:`ContactLaw.hertz_secant_ratio` at the level's mean pair force.

    Ip2 gives a new contact Hertz's kno from the materials; the adapter replaces it at the next update.
    For a rough law at light load Hertz is ~5x too stiff, and the kicks of new contacts keep a packing
    near jamming from settling. The material modulus is read only by Ip2 (the law, the time step and
    the records use the case's modulus), so this changes the first steps of new contacts only.
    """
    law = scene.law
    if law.is_stock_hertz:
        return
    radius = float(np.mean(scene.radii_m))
    force = stress_pa * (2.0 * radius) ** 2
    ratio = float(law.hertz_secant_ratio(force, radius, radius))
    O.materials[scene.grain_material].young = scene.run.young_modulus_pa * ratio
    if scene.wall_ids:  # a periodic cell has no walls (and its wall material is the grains')
        O.materials[scene.wall_material].young = WALL_STIFFNESS_RATIO * scene.run.young_modulus_pa * ratio
