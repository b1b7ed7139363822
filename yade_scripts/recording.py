"""Measure the box: side lengths, wall forces and stresses, residuals."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from yade import O

from yade_scripts.scene import Scene


@dataclass(frozen=True)
class BoxState:
    side_m: np.ndarray  # (3,) inner box sides
    wall_force_n: np.ndarray  # (6,) compressive force on each wall
    wall_stress_pa: np.ndarray  # (6,) force / current face area

    @property
    def volume_m3(self) -> float:
        return float(np.prod(self.side_m))

    @property
    def effective_stress_pa(self) -> float:
        """Mean of the six wall stresses (for one grain they are equal)."""
        return float(np.mean(self.wall_stress_pa))


def box_state(scene: Scene) -> BoxState:
    """Inner box sides and the force the grains exert on each wall, at the same instant.

    O.forces holds the forces of the last step, computed before NewtonIntegrator moved the walls
    by vel*dt; undoing that move keeps sides and forces consistent (else K0 errs by ~tol/Delta).
    """
    states = [O.bodies[wall].state for wall in scene.wall_ids]
    positions = [state.pos - state.vel * O.dt for state in states]
    thickness = 2.0 * scene.wall_half_thickness_m
    side = np.array([float(positions[2 * axis + 1][axis] - positions[2 * axis][axis]) - thickness
                     for axis in range(3)])
    force = np.array([abs(float(O.forces.f(wall)[index // 2])) for index, wall in enumerate(scene.wall_ids)])
    face_area = np.array([side[(axis + 1) % 3] * side[(axis + 2) % 3] for axis in range(3)])
    return BoxState(side, force, force / np.repeat(face_area, 2))


def stress_residual(state: BoxState, target_pa: float) -> float:
    """max over walls of |sigma_wall / sigma_target - 1|."""
    return float(np.max(np.abs(state.wall_stress_pa / target_pa - 1.0)))


def wall_approach_m(scene: Scene, state: BoxState) -> float:
    """Mean approach delta of a wall toward the grain centre: R - side/2 (single grain)."""
    return float(np.mean(scene.radius_m - 0.5 * state.side_m))
