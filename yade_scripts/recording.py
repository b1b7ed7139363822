"""Measure the box: side lengths, wall forces and stresses, residuals.

Quantities stay in YADE's own Real type (float, or mpmath mpf in the long-double, float128 and
mpfr150 builds) until a final value is stored, so the higher-precision builds keep their digits
through the probe differences; only results are converted to float.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import yade.math as real_math
from yade import O

from yade_scripts.scene import Scene

Real = Any  # float or mpmath.mpf, whichever the YADE build uses


@dataclass(frozen=True)
class BoxState:
    side_m: tuple[Real, Real, Real]  # inner box sides along x, y, z
    wall_force_n: tuple[Real, ...]  # compressive force on each of the six walls
    wall_stress_pa: tuple[Real, ...]  # force / current face area

    @property
    def volume_m3(self) -> Real:
        return self.side_m[0] * self.side_m[1] * self.side_m[2]

    @property
    def effective_stress_pa(self) -> Real:
        """Mean of the six wall stresses (for one grain they are equal)."""
        return sum(self.wall_stress_pa) / 6

    @property
    def mean_wall_force_n(self) -> float:
        return float(sum(self.wall_force_n) / 6)


def box_state(scene: Scene) -> BoxState:
    """Inner box sides and the force the grains exert on each wall, at the same instant.

    O.forces holds the forces of the last step, computed before NewtonIntegrator moved the walls
    by vel*dt; undoing that move keeps sides and forces consistent (else K0 errs by ~tol/Delta).
    """
    states = [O.bodies[wall].state for wall in scene.wall_ids]
    positions = [state.pos - state.vel * O.dt for state in states]
    thickness = 2.0 * scene.wall_half_thickness_m
    side = tuple(positions[2 * axis + 1][axis] - positions[2 * axis][axis] - thickness for axis in range(3))
    force = tuple(abs(O.forces.f(wall)[index // 2]) for index, wall in enumerate(scene.wall_ids))
    face_area = [side[(axis + 1) % 3] * side[(axis + 2) % 3] for axis in range(3)]
    stress = tuple(force[index] / face_area[index // 2] for index in range(6))
    return BoxState(side, force, stress)


def stress_residual(state: BoxState, target_pa: float) -> float:
    """max over walls of |sigma_wall / sigma_target - 1|."""
    return float(max(abs(stress / target_pa - 1) for stress in state.wall_stress_pa))


def log_volume_ratio(low: BoxState, high: BoxState) -> Real:
    """ln(V_low / V_high) in YADE's precision: the volumetric strain between two probes."""
    return real_math.log(low.volume_m3 / high.volume_m3)


def wall_approach_m(scene: Scene, state: BoxState) -> float:
    """Mean approach delta of a wall toward the grain centre: R - side/2 (single grain)."""
    return float(np.mean([float(scene.radius_m - side / 2) for side in state.side_m]))
