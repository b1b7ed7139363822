"""Servo the six walls to each stress level and probe K0 around it.

The driver steps YADE from Python (``O.step()``; ``O.run(n, True)`` costs ~40 ms a call) and
checks equilibrium every ``numerics.check_interval`` steps: the wall-stress residual and the
law residual must both be below ``numerics.residual_tolerance``. ``unbalancedForce`` is not
used: it is ~0 for one centred sphere whatever the walls do.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

from yade import O, utils

from yade_scripts import recording
from yade_scripts.scene import Scene


class EquilibriumNotReached(RuntimeError):
    pass


@dataclass(frozen=True)
class Equilibrium:
    target_pa: float
    state: recording.BoxState
    steps: int
    stress_residual: float
    law_residual: float
    unbalanced_force: float = 0.0
    law_stress_residual: float = 0.0  # force-weighted law residual (LawAdapter.stress_weighted_residual)


def set_servo_goal(scene: Scene, target_pa: float) -> None:
    # YADE's sign convention: compression is negative.
    scene.servo.goal1 = scene.servo.goal2 = scene.servo.goal3 = -target_pa


def servo_speed_limit(scene: Scene, target_pa: float) -> float:
    """Wall speed cap for one level [m/s]: the case's cap, but a small fraction of the level's overlap per step.

    Out of contact, TriaxialStressController moves each wall by max_vel*dt per step. A step larger than the
    overlap the level needs makes the walls bounce in and out of contact for ever (seen at 1 kPa with the time
    step set for 500 MPa), so the cap follows the level. Between law updates a contact keeps its kno, so its
    force lags the law by about (d ln F / d ln un) x (relative overlap change): steep laws (a rough surface at
    light load) get a proportionally smaller step, Hertz (slope 3/2) a tenth of the overlap.
    """
    cap = scene.run.config["numerics"]["servo_max_velocity_m_s"]
    force = target_pa * (2.0 * scene.radius_m) ** 2
    overlap = float(scene.law.overlap_from_force(force, scene.radius_m))
    log_slope = float(scene.law.force_exponent(force, scene.radius_m))
    fraction = 0.1 * min(1.0, 1.5 / max(log_slope, 1e-12))
    return min(cap, fraction * overlap / float(O.dt))


def law_check(scene: Scene, max_residual: float) -> float:
    """The law residual the equilibrium test uses: for one grain the largest contact's (six equal contacts),
    for an assembly the force-weighted one, sum |F_yade - F_law| / sum F_law, which bounds the error of the
    stresses the contacts carry. In a dense packing at 100 MPa the lateral-extension offsets reach a third of
    the overlaps, and single contacts stay a few % off the coupled law between updates while the weighted
    residual is ~1e-3 (measured, benchmarks/results/packing_performance_notes.md)."""
    return scene.adapter.stress_weighted_residual if scene.is_assembly else max_residual


def equilibrate(scene: Scene, target_pa: float, tolerance: float | None = None,
                unbalanced_tolerance: float | None = None) -> Equilibrium:
    """Step until every wall carries ``target_pa`` and every contact obeys the law.

    Assemblies also need YADE's ``unbalancedForce`` (mean resultant on the grains over the mean contact
    force) below ``packing.unbalanced_force_tolerance``: the walls can balance while grains still move.
    """
    numerics = scene.run.config["numerics"]
    tolerance = numerics["residual_tolerance"] if tolerance is None else tolerance
    interval = numerics["check_interval"]
    if scene.is_assembly and unbalanced_tolerance is None:
        unbalanced_tolerance = scene.run.config["packing"]["unbalanced_force_tolerance"]
    law_tolerance = tolerance
    if scene.is_assembly and scene.run.config["packing"]["law_residual_tolerance"] > 0:
        law_tolerance = max(tolerance, scene.run.config["packing"]["law_residual_tolerance"])
    set_servo_goal(scene, target_pa)
    if not scene.is_assembly:
        scene.servo.max_vel = servo_speed_limit(scene, target_pa)
    else:
        from yade_scripts.packing import match_new_contact_stiffness

        match_new_contact_stiffness(scene, target_pa)
    steps = 0
    unbalanced = 0.0
    while steps < numerics["max_steps_per_level"]:
        for _ in range(interval):
            O.step()
        steps += interval
        law_residual = law_check(scene, scene.adapter.update())
        if scene.is_assembly and law_residual >= law_tolerance:
            # random packings make new contacts between law updates (they start with YADE's own kno):
            # re-impose, take one step so the forces follow, and judge the residual after that
            O.step()
            steps += 1
            law_residual = law_check(scene, scene.adapter.update())
        state = recording.box_state(scene)
        residual = recording.stress_residual(state, target_pa)
        if residual < tolerance and law_residual < law_tolerance:
            if scene.is_assembly:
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
    low: Equilibrium
    high: Equilibrium
    wall_seconds: float
    centre_record: tuple | None = None  # what ``at_centre`` returned (assemblies: packing columns, fabric)
    repeats: int = 0  # times the probes were repeated because the packing rearranged (see probe_level)
    earlier_steps: int = 0  # steps of the discarded probe sets

    @property
    def steps(self) -> int:
        return self.earlier_steps + self.low.steps + self.centre.steps + self.high.steps

    @property
    def half_moduli_pa(self) -> tuple[float, float]:
        """K0 of the lower half (sigma-, sigma) and of the upper half (sigma, sigma+) of the probe [Pa]."""
        def modulus(first: Equilibrium, second: Equilibrium) -> float:
            stress_step = second.state.effective_stress_pa - first.state.effective_stress_pa
            return float(stress_step / recording.log_volume_ratio(first.state, second.state))

        return modulus(self.low, self.centre), modulus(self.centre, self.high)

    @property
    def half_modulus_mismatch(self) -> float:
        """|K_upper - K_lower| / K0 [-]: ~n Delta for an elastic response (K0 ~ sigma'^n), O(1) when the packing
        rearranged (a contact network collapsing) between the probes."""
        lower, upper = self.half_moduli_pa
        return abs(upper - lower) / abs(self.bulk_modulus_pa)

    def half_modulus_noise(self, probe_relative_size: float) -> float:
        """Bound on the mismatch that the equilibrium tolerances alone allow [-]: each half is a stress step of
        ~sigma' Delta, measured with the stress and (force-weighted) law residuals of its two equilibria."""
        def error(equilibrium: Equilibrium) -> float:
            return equilibrium.stress_residual + equilibrium.law_stress_residual

        return (error(self.low) + 2.0 * error(self.centre) + error(self.high)) / probe_relative_size

    def is_elastic(self, tolerance: float, probe_relative_size: float) -> bool:
        """Both halves of the probe agree within ``tolerance`` plus the noise bound (always, for tolerance 0)."""
        return tolerance <= 0 or self.half_modulus_mismatch <= tolerance + self.half_modulus_noise(probe_relative_size)

    @property
    def probe_volumetric_strain(self) -> float:
        """ln(V- / V+): the logarithmic volumetric strain between the probes (compression positive)."""
        return float(recording.log_volume_ratio(self.low.state, self.high.state))

    @property
    def bulk_modulus_pa(self) -> float:
        """K0 = (sigma+ - sigma-) / ln(V- / V+) from the measured (not target) probe stresses.

        Differences are taken in YADE's own precision before conversion to float.
        """
        stress_step = self.high.state.effective_stress_pa - self.low.state.effective_stress_pa
        return float(stress_step / recording.log_volume_ratio(self.low.state, self.high.state))


MAX_PROBE_REPEATS = 2  # a packing that keeps rearranging at a level is recorded as it is (and warned about)


def probe_level(scene: Scene, target_pa: float, at_centre=None) -> LevelResult:
    """Equilibria at sigma'(1 - Delta), sigma', sigma'(1 + Delta), loading upward.

    ``at_centre(scene, centre)``, if given, runs at the centre equilibrium (fabric, shear probes) before
    the upper probe; its return value is kept in ``centre_record``.

    A random packing can rearrange inside a probe (a force chain buckles and the box collapses a little):
    its volume change is then not elastic, and one half of the probe gives a modulus several times off the
    other's (K0 = 1.5e8 Pa instead of 4.7e8 Pa, seen once in an N = 300 rough-law run at 3.2 MPa). When the
    two halves differ by more than ``packing.probe_repeat_tolerance`` beyond what the tolerances allow
    (:meth:`LevelResult.half_modulus_noise`), the probes are repeated on the rearranged packing, up to
    MAX_PROBE_REPEATS times. A single grain cannot rearrange and is never repeated.
    """
    delta = scene.run.config["loading"]["probe_relative_size"]
    tolerance = scene.run.config["packing"]["probe_repeat_tolerance"] if scene.is_assembly else 0.0
    started = time.perf_counter()
    earlier_steps = 0
    for repeat in range(MAX_PROBE_REPEATS + 1):
        low = equilibrate(scene, target_pa * (1.0 - delta))
        centre = equilibrate(scene, target_pa)
        record = at_centre(scene, centre) if at_centre is not None else None
        high = equilibrate(scene, target_pa * (1.0 + delta))
        result = LevelResult(centre, low, high, time.perf_counter() - started, record, repeat, earlier_steps)
        if result.is_elastic(tolerance, delta):
            break
        earlier_steps = result.steps
    return result
