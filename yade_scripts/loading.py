"""Load the scene: servo the six walls to each stress level and measure its moduli there: the stiffness-matrix
moduli at the level's one equilibrium (``loading.modulus = "stiffness_matrix"``, assemblies' default), or K0
probes around it and (assemblies) the deviatoric shear probes for G0.

The driver steps YADE from Python (``O.step()``; ``O.run(n, True)`` costs ~40 ms a call) and
checks equilibrium every ``numerics.check_interval`` steps: the wall-stress residual and the
law residual must both be below ``numerics.residual_tolerance``, plus what the scene's
:class:`~yade_scripts.scene.EquilibriumTest` adds (YADE's ``unbalancedForce`` for assemblies: it is
~0 for one centred sphere whatever the walls do, so one grain is not tested on it).

In a periodic cell (``packing.boundary = "periodic"``) the cell controller takes the walls' place
(:mod:`yade_scripts.cell`): the goal sigma' I, the stress residual from the cell's stress (normal and shear
components), the same law residual and unbalanced force; the probes are cell stresses sigma'(1 -+ Delta).
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Callable

from yade import O, utils

from yade_scripts import cell, enthalpy_states, level_approach, recording
from yade_scripts.scene import Scene, match_new_contact_stiffness


class EquilibriumNotReached(RuntimeError):
    pass


@dataclass(frozen=True)
class Equilibrium:
    target_pa: float
    state: recording.BoxState  # cell.CellState in a periodic cell
    steps: int
    stress_residual: float
    law_residual: float
    unbalanced_force: float = 0.0
    law_stress_residual: float = 0.0  # force-weighted law residual (LawAdapter.stress_weighted_residual)
    settles: int = 0  # extra settling rounds until the state was stable (settle_to_stable; periodic random only)


def set_servo_goal(scene: Scene, target_pa: float) -> None:
    # YADE's sign convention: compression is negative.
    scene.servo.goal1 = scene.servo.goal2 = scene.servo.goal3 = -target_pa


def servo_speed_limit(scene: Scene, target_pa: float) -> float:
    """Wall speed cap for one level [m/s]: the case's cap, but a small fraction of the level's overlap per step.

    Out of contact, TriaxialStressController moves each wall by max_vel*dt per step. A step larger than the
    overlap the level needs makes the walls bounce in and out of contact for ever (a time step set for the
    highest level is far too long for the lowest), so the cap follows the level. Between law updates a contact keeps its kno, so its
    force lags the law by about (d ln F / d ln un) x (relative overlap change): steep laws (a rough surface at
    light load) get a proportionally smaller step, Hertz (slope 3/2) a tenth of the overlap.
    """
    cap = scene.run.numerics.servo_max_velocity_m_s
    force = target_pa * (2.0 * scene.radius_m) ** 2
    overlap = float(scene.law.overlap_from_force(force, scene.radius_m))
    log_slope = float(scene.law.force_exponent(force, scene.radius_m))
    fraction = 0.1 * min(1.0, 1.5 / max(log_slope, 1e-12))
    return min(cap, fraction * overlap / float(O.dt))


def law_check(scene: Scene, max_residual: float) -> float:
    """The law residual the equilibrium test uses: for one grain the largest contact's (six equal contacts),
    for an assembly the force-weighted one, sum |F_yade - F_law| / sum F_law, which bounds the error of the
    stresses the contacts carry (single contacts of a dense packing stay further off the coupled
    lateral-extension law between updates than the stresses they sum to)."""
    return scene.adapter.stress_weighted_residual if scene.equilibrium.weighted_law_residual else max_residual


def equilibrate(scene: Scene, target_pa: float, tolerance: float | None = None,
                unbalanced_tolerance: float | None = None, minimum_steps: int = 0) -> Equilibrium:
    """Step until every wall carries ``target_pa`` and every contact obeys the law (not before ``minimum_steps``).

    Assemblies also need YADE's ``unbalancedForce`` (mean resultant on the grains over the mean contact
    force) below ``packing.unbalanced_force_tolerance``: the walls can balance while grains still move.
    """
    numerics = scene.run.numerics
    test = scene.equilibrium
    tolerance = numerics.residual_tolerance if tolerance is None else tolerance
    interval = numerics.check_interval
    if unbalanced_tolerance is None:
        unbalanced_tolerance = test.unbalanced_force_tolerance
    law_tolerance = max(tolerance, test.law_residual_tolerance) if test.law_residual_tolerance > 0 else tolerance
    periodic = scene.periodic
    if periodic:  # the cell controller: the same acceptance, the stress residual from the cell's stress
        cell.set_cell_goal(scene, target_pa)
    else:
        set_servo_goal(scene, target_pa)
    if test.wall_speed_per_level:
        scene.servo.max_vel = servo_speed_limit(scene, target_pa)
    else:
        match_new_contact_stiffness(scene, target_pa)
    steps = 0
    unbalanced = 0.0
    while steps < numerics.max_steps_per_level:
        if periodic:  # maxStrainRate is per second: follow the stiffness-based time step
            cell.cap_strain_rate(scene)
        for _ in range(interval):
            O.step()
        steps += interval
        law_residual = law_check(scene, scene.adapter.update())
        if test.reupdate_new_contacts and law_residual >= law_tolerance:
            # random packings make new contacts between law updates (they start with YADE's own kno):
            # re-impose, take one step so the forces follow, and judge the residual after that
            O.step()
            steps += 1
            law_residual = law_check(scene, scene.adapter.update())
        if periodic:
            state = cell.cell_state(scene)
            residual = cell.stress_residual(state, target_pa)
            cell.hold_cell_shear(scene, state, target_pa)
        else:
            state = recording.box_state(scene)
            residual = recording.stress_residual(state, target_pa)
        scene.progress.every(lambda: f"equilibrating at sigma'={target_pa:.4g} Pa: stress residual {residual:.2g} "
                                     f"(to {tolerance:g}), law residual {law_residual:.2g}, {steps} steps")
        if residual < tolerance and law_residual < law_tolerance and steps >= minimum_steps:
            if unbalanced_tolerance is not None:
                unbalanced = float(utils.unbalancedForce())
                if not unbalanced < unbalanced_tolerance:
                    continue
            return Equilibrium(target_pa, state, steps, residual, law_residual, unbalanced,
                               scene.adapter.stress_weighted_residual)
    raise EquilibriumNotReached(
        f"{scene.run.run_id}: no equilibrium at {target_pa:.6g} Pa after {steps} steps "
        f"(stress residual {residual:.3g}, law residual {law_residual:.3g}, unbalanced force {unbalanced:.3g}; "
        f"tolerance {tolerance:g})")


@dataclass(frozen=True)
class LevelResult:
    centre: Equilibrium
    low: Equilibrium | None  # the probes sigma'(1 -+ Delta): None where the level ran none (loading.modulus)
    high: Equilibrium | None
    wall_seconds: float
    centre_record: tuple | None = None  # what ``at_centre`` returned (the level's linear and packing columns)
    repeats: int = 0  # times the probes were repeated because the packing rearranged (see probe_level)
    earlier_steps: int = 0  # steps of the discarded probe sets

    @property
    def probed(self) -> bool:
        return self.low is not None and self.high is not None

    @property
    def equilibria(self) -> tuple[Equilibrium, ...]:
        return (self.low, self.centre, self.high) if self.probed else (self.centre,)

    @property
    def steps(self) -> int:
        return self.earlier_steps + sum(equilibrium.steps for equilibrium in self.equilibria)

    @property
    def half_moduli_pa(self) -> tuple[float, float]:
        """K0 of the lower half (sigma-, sigma) and of the upper half (sigma, sigma+) of the probe [Pa]."""
        def modulus(first: Equilibrium, second: Equilibrium) -> float:
            stress_step = second.state.effective_stress_pa - first.state.effective_stress_pa
            return float(stress_step / recording.log_volume_ratio(first.state, second.state))

        if not self.probed:
            return float("nan"), float("nan")
        return modulus(self.low, self.centre), modulus(self.centre, self.high)

    @property
    def half_modulus_mismatch(self) -> float:
        """|K_upper - K_lower| / K0 [-]: ~n Delta for an elastic response (K0 ~ sigma'^n), O(1) when the packing
        rearranged (a contact network collapsing) between the probes; NaN without probes."""
        lower, upper = self.half_moduli_pa
        return abs(upper - lower) / abs(self.probe_bulk_modulus_pa) if self.probed else float("nan")

    def half_modulus_noise(self, probe_relative_size: float) -> float:
        """Bound on the mismatch that the equilibrium tolerances alone allow [-]: each half is a stress step of
        ~sigma' Delta, measured with the stress and (force-weighted) law residuals of its two equilibria."""
        def error(equilibrium: Equilibrium) -> float:
            return equilibrium.stress_residual + equilibrium.law_stress_residual

        if not self.probed:
            return float("nan")
        return (error(self.low) + 2.0 * error(self.centre) + error(self.high)) / probe_relative_size

    def is_elastic(self, tolerance: float, probe_relative_size: float) -> bool:
        """Both halves of the probe agree within ``tolerance`` plus the noise bound (always, for tolerance 0, and
        for a level without probes)."""
        if tolerance <= 0 or not self.probed:
            return True
        return self.half_modulus_mismatch <= tolerance + self.half_modulus_noise(probe_relative_size)

    @property
    def probe_volumetric_strain(self) -> float:
        """ln(V- / V+): the logarithmic volumetric strain between the probes (compression positive); NaN without."""
        if not self.probed:
            return float("nan")
        return float(recording.log_volume_ratio(self.low.state, self.high.state))

    @property
    def probe_bulk_modulus_pa(self) -> float:
        """K0 = (sigma+ - sigma-) / ln(V- / V+) from the measured (not target) probe stresses; NaN without probes.

        Differences are taken in YADE's own precision before conversion to float.
        """
        if not self.probed:
            return float("nan")
        stress_step = self.high.state.effective_stress_pa - self.low.state.effective_stress_pa
        return float(stress_step / recording.log_volume_ratio(self.low.state, self.high.state))


STABILITY_SETTLES = 40  # settle_to_stable: rounds at most (200 k steps; N = 1000 at 100 kPa needed ~110 k)
STABILITY_SETTLE_STEPS = 5_000  # settle_to_stable: steps at least per round (about a second of kernel per round)
MAX_PROBE_REPEATS = 2  # a packing that keeps rearranging at a level is recorded as it is (and warned about)


class ImplausibleState(RuntimeError):
    """A level's equilibrium is no packing in its box (grains through a wall, porosity out of bounds)."""


def approach_level(scene: Scene, target_pa: float) -> Equilibrium:
    """The equilibrium at ``target_pa`` from the last recorded level: with ``numerics.level_approach =
    "strain_jump"`` (random packings) first the jump its tangent moduli predict (:mod:`yade_scripts.level_approach`;
    none for the first level, after a shear probe or where the kernel gave no moduli); with
    "enthalpy_minimisation" (frictionless Hertz) first the enthalpy minimum at ``target_pa`` nearest the last level
    (:func:`yade_scripts.enthalpy_states.relax_to_level`; a few iterations at the first level if the preparation put
    it there); then :func:`equilibrate`, the same acceptance test every way. The returned steps include the jump's."""
    jumped = 0
    if scene.run.numerics.level_approach == "enthalpy_minimisation":
        enthalpy_states.relax_to_level(scene, target_pa)
    elif scene.tangent_moduli is not None and scene.is_assembly and scene.run.numerics.level_approach == "strain_jump":
        plan = level_approach.jump_plan(scene, scene.tangent_moduli, target_pa)
        jumped = level_approach.strain_jump(scene, plan)
    scene.tangent_moduli = None  # the packing has moved on from the state they describe
    equilibrium = equilibrate(scene, target_pa)
    return dataclasses.replace(equilibrium, steps=equilibrium.steps + jumped)


def checked_equilibrium(scene: Scene, target_pa: float) -> Equilibrium:
    """:func:`approach_level`, then the state check (:func:`recording.state_problem` in walls,
    :func:`cell.state_problem` in a periodic cell): every recorded level is a packing in its box or cell."""
    centre = approach_level(scene, target_pa)
    if scene.periodic and scene.kind.is_random:
        centre = settle_to_stable(scene, target_pa, centre)
    problem = (cell.state_problem if scene.periodic else recording.state_problem)(scene, centre.state)
    if problem:
        raise ImplausibleState(f"{scene.run.run_id}: at {target_pa:.6g} Pa {problem}")
    return centre


def settle_to_stable(scene: Scene, target_pa: float, centre: Equilibrium) -> Equilibrium:
    """A random packing in a periodic cell: while the equilibrium is not a stable one (:func:`cell.stable_state`),
    keep the cell at ``target_pa`` for STABILITY_SETTLE_STEPS more steps and take the next equilibrium, at most
    STABILITY_SETTLES times (then the level is recorded as it is, its flags saying why it has no K0 or G0).
    Returns the last equilibrium with every step counted; ``settles`` in it says how many were needed."""
    steps, settles = centre.steps, 0
    while settles < STABILITY_SETTLES and not cell.stable_state(scene, centre.state):
        scene.progress.say(f"sigma'={target_pa:.4g} Pa: not yet a stable equilibrium, settling {settles + 1}"
                           f"/{STABILITY_SETTLES} ({steps} steps so far)")
        centre = equilibrate(scene, target_pa, minimum_steps=STABILITY_SETTLE_STEPS)
        steps += centre.steps
        settles += 1
    return dataclasses.replace(centre, steps=steps, settles=settles)


def measure_level(scene: Scene, target_pa: float,
                  at_centre: Callable[[Scene, Equilibrium], tuple] | None = None) -> LevelResult:
    """One stress level: with ``loading.modulus = "stiffness_matrix"`` (and no ``probe_cross_check``) a single
    equilibrium at sigma' and ``at_centre`` (whose linear moduli are the level's), else :func:`probe_level`."""
    loading = scene.run.loading
    if loading.modulus == "probes" or loading.probe_cross_check:
        return probe_level(scene, target_pa, at_centre)
    started = time.perf_counter()
    centre = checked_equilibrium(scene, target_pa)
    record = at_centre(scene, centre) if at_centre is not None else None
    return LevelResult(centre, None, None, time.perf_counter() - started, record)


def probe_level(scene: Scene, target_pa: float,
                at_centre: Callable[[Scene, Equilibrium], tuple] | None = None) -> LevelResult:
    """Equilibria at sigma'(1 - Delta), sigma', sigma'(1 + Delta), loading upward.

    ``at_centre(scene, centre)``, if given, runs at the centre equilibrium (fabric, shear probes) before
    the upper probe; its return value is kept in ``centre_record``.

    A random packing can rearrange inside a probe (a force chain buckles and the box collapses a little):
    its volume change is then not elastic, and one half of the probe gives a modulus several times off the
    other's. When the two halves differ by more than ``packing.probe_repeat_tolerance`` beyond what the
    tolerances allow (:meth:`LevelResult.half_modulus_noise`), the probes are repeated on the rearranged
    packing, up to MAX_PROBE_REPEATS times. A single grain cannot rearrange and is never repeated.
    """
    delta = scene.run.loading.probe_relative_size
    tolerance = scene.equilibrium.probe_repeat_tolerance
    started = time.perf_counter()
    earlier_steps = 0
    scene.tangent_moduli = None  # the lower probe moves the packing first: no strain jump to the centre
    for repeat in range(MAX_PROBE_REPEATS + 1):
        low = equilibrate(scene, target_pa * (1.0 - delta))
        centre = checked_equilibrium(scene, target_pa)
        record = at_centre(scene, centre) if at_centre is not None else None
        high = equilibrate(scene, target_pa * (1.0 + delta))
        result = LevelResult(centre, low, high, time.perf_counter() - started, record, repeat, earlier_steps)
        if result.is_elastic(tolerance, delta):
            break
        earlier_steps = result.steps
    return result


def _move_walls(scene: Scene, displacement: list[float], steps: int = 20) -> None:
    """Move each wall by ``displacement[index]`` along its axis over ``steps`` steps (servo must be dead)."""
    for _ in range(steps):
        for index, wall in enumerate(scene.wall_ids):
            velocity = [0.0, 0.0, 0.0]
            velocity[index // 2] = displacement[index] / (steps * O.dt)
            O.bodies[wall].state.vel = tuple(velocity)
        O.step()
    for wall in scene.wall_ids:
        O.bodies[wall].state.vel = (0.0, 0.0, 0.0)


def _relax(scene: Scene, tolerance: float) -> int:
    """Step with the walls held until the grains are in equilibrium (unbalanced force below ``tolerance``)."""
    numerics = scene.run.numerics
    steps = 0
    while steps < numerics.max_steps_per_level:
        for _ in range(numerics.check_interval):
            O.step()
        steps += numerics.check_interval
        law_residual = scene.adapter.update()
        if law_residual >= numerics.residual_tolerance:  # new contacts start with YADE's kno: re-impose, step
            O.step()
            steps += 1
            law_residual = scene.adapter.update()
        law_tolerance = max(numerics.residual_tolerance, scene.run.packing.law_residual_tolerance)
        if utils.unbalancedForce() < tolerance and law_residual < law_tolerance:
            return steps
    raise RuntimeError(f"{scene.run.run_id}: shear probe did not relax in {steps} steps")


def shear_probe(scene: Scene) -> tuple[float, float, int]:
    """G0 from deviatoric strain probes eps_xx = -eps_yy = +-gamma (compression positive), z walls held.

    From the servo-equilibrated level the servo is switched off; x walls move in and y walls out by
    gamma L/2 each (then the opposite), the grains relax with the walls fixed, and

        G0 = Delta(sigma_xx - sigma_yy) / (2 Delta(eps_xx - eps_yy)),   eps = -ln(L / L_0) per axis,

    between the two probe states. Returns (G0 [Pa], gamma, steps); the walls are put back and the servo
    re-enabled (the next level re-equilibrates).
    """
    gamma = scene.run.packing.shear_probe_strain
    tolerance = scene.run.packing.unbalanced_force_tolerance
    scene.servo.dead = True
    base = recording.box_state(scene)
    side0 = [float(s) for s in base.side_m]
    states, steps = [], 0
    current = [0.0, 0.0]
    for sign in (1.0, -1.0):
        target = [sign * gamma * side0[0] / 2.0, -sign * gamma * side0[1] / 2.0]  # inward travel of x, y walls
        move = [target[0] - current[0], target[1] - current[1]]
        _move_walls(scene, [move[0], -move[0], move[1], -move[1], 0.0, 0.0])
        current = target
        steps += 20 + _relax(scene, tolerance)
        states.append(recording.box_state(scene))
    _move_walls(scene, [-current[0], current[0], -current[1], current[1], 0.0, 0.0])
    scene.servo.dead = False

    def deviator(state):
        stress = [float(s) for s in state.wall_stress_pa]
        sides = [float(s) for s in state.side_m]
        sxx, syy = (stress[0] + stress[1]) / 2.0, (stress[2] + stress[3]) / 2.0
        exx, eyy = -math.log(sides[0] / side0[0]), -math.log(sides[1] / side0[1])
        return sxx - syy, exx - eyy

    (s_plus, e_plus), (s_minus, e_minus) = deviator(states[0]), deviator(states[1])
    return (s_plus - s_minus) / (2.0 * (e_plus - e_minus)), gamma, steps


def grain_level_record(scene: Scene, centre: Equilibrium) -> tuple[dict, dict]:
    """The ``at_centre`` hook of the single grain: the stiffness-matrix moduli (:func:`recording.linear_moduli`)."""
    columns, flags = recording.linear_moduli(scene, recording.contact_snapshot(scene), centre.state)
    return columns, {"linear_flags": flags}


def packing_level_record(scene: Scene, centre: Equilibrium) -> tuple[dict, dict]:
    """The ``at_centre`` hook of assemblies: :func:`recording.packing_measurements` at the centre equilibrium,
    then the shear probes if the case asks for them (their G0 and strain go into the same row). G0
    (``shear_modulus_pa``) is the stiffness matrix's mean deviatoric modulus, or the probe's with
    ``loading.modulus = "probes"``."""
    measure = cell.packing_measurements if scene.periodic else recording.packing_measurements
    row, detail = measure(scene, centre.state, centre.unbalanced_force)
    detail["stability_settles"] = centre.settles
    if scene.run.packing.shear_probe:
        row["probe_shear_modulus_pa"], row["shear_probe_strain"], detail["extra_steps"] = shear_probe(scene)
        scene.tangent_moduli = None  # the probe moved the packing: no strain jump from these moduli
    usable = detail.get("linear_flags", {}).get("servo_shear_modulus", False)  # stiffness_matrix.servo_measurable
    row["shear_modulus_pa"] = (row["probe_shear_modulus_pa"] if scene.run.loading.modulus == "probes"
                               else row["linear_shear_modulus_pa"] if usable else float("nan"))
    row["timestep_s"] = float(O.dt)  # after the probes: the stiffness-based step follows them
    return row, detail
