"""Servo the six walls to each stress level and probe K0 around it.

The driver steps YADE from Python (``O.step()``; ``O.run(n, True)`` costs ~40 ms a call) and
checks equilibrium every ``numerics.check_interval`` steps: the wall-stress residual and the
law residual must both be below ``numerics.residual_tolerance``. ``unbalancedForce`` is not
used: it is ~0 for one centred sphere whatever the walls do.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

from yade import O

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


def set_servo_goal(scene: Scene, target_pa: float) -> None:
    # YADE's sign convention: compression is negative.
    scene.servo.goal1 = scene.servo.goal2 = scene.servo.goal3 = -target_pa


def equilibrate(scene: Scene, target_pa: float) -> Equilibrium:
    """Step until every wall carries ``target_pa`` and every contact obeys the law."""
    numerics = scene.run.config["numerics"]
    tolerance = numerics["residual_tolerance"]
    interval = numerics["check_interval"]
    set_servo_goal(scene, target_pa)
    steps = 0
    while steps < numerics["max_steps_per_level"]:
        for _ in range(interval):
            O.step()
        steps += interval
        law_residual = scene.adapter.update()
        state = recording.box_state(scene)
        residual = recording.stress_residual(state, target_pa)
        if residual < tolerance and law_residual < tolerance:
            return Equilibrium(target_pa, state, steps, residual, law_residual)
    raise EquilibriumNotReached(
        f"{scene.run.run_id}: no equilibrium at {target_pa:.6g} Pa after {steps} steps "
        f"(stress residual {residual:.3g}, law residual {law_residual:.3g}, tolerance {tolerance:g})")


@dataclass(frozen=True)
class LevelResult:
    centre: Equilibrium
    low: Equilibrium
    high: Equilibrium
    wall_seconds: float

    @property
    def steps(self) -> int:
        return self.low.steps + self.centre.steps + self.high.steps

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


def probe_level(scene: Scene, target_pa: float) -> LevelResult:
    """Equilibria at sigma'(1 - Delta), sigma', sigma'(1 + Delta), loading upward."""
    delta = scene.run.config["loading"]["probe_relative_size"]
    started = time.perf_counter()
    low = equilibrate(scene, target_pa * (1.0 - delta))
    centre = equilibrate(scene, target_pa)
    high = equilibrate(scene, target_pa * (1.0 + delta))
    return LevelResult(centre, low, high, time.perf_counter() - started)
