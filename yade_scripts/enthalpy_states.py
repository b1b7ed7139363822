"""A YADE scene set to a minimum of its Hertz enthalpy (``packing.compaction`` and ``numerics.level_approach`` =
"enthalpy_minimisation"; frictionless Hertz only): the grains and the six walls or the periodic cell are read from
YADE, the minimum at the stress goal is found outside YADE (:mod:`analysis.enthalpy_minimisation`) and written back,
every grain at rest. YADE then accepts the level with its own controller and tests (stress residual, unbalanced
force, the stiffness matrix's stability in a cell), as after any other approach.

Why: a frictionless packing near jamming reaches a stable equilibrium under damped dynamics only after a long creep
along its soft modes (benchmarks/results/periodic_notes.md: 140 k steps for N = 1000 at 100 kPa, no settled first
level in 35 minutes at N = 4000, in the cell and in walls). A minimum of the enthalpy is the state that creep ends
in: a quasi-static compression of frictionless grains is the path of the enthalpy's local minimum.

Units: m, Pa.
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np
from yade import O, utils

from analysis.enthalpy_minimisation import (minimise_enthalpy, minimise_walled_enthalpy, relax_in_cell,
                                            relax_in_walls)
from yade_scripts.cell import matrix_of
from yade_scripts.scene import Scene, match_new_contact_stiffness


def grain_positions_m(scene: Scene) -> np.ndarray:
    """(n, 3) grain centres as YADE holds them (in a cell: not wrapped)."""
    return np.array([[float(x) for x in O.bodies[body].state.pos] for body in scene.grain_ids])


def wall_faces_m(scene: Scene) -> np.ndarray:
    """(6,) the walls' inner faces x-, x+, y-, y+, z-, z+ [m] (a wall's centre is half its thickness outside)."""
    thickness = scene.wall_half_thickness_m
    return np.array([float(O.bodies[body].state.pos[index // 2]) + (thickness if index % 2 == 0 else -thickness)
                     for index, body in enumerate(scene.wall_ids)])


def place_grains(scene: Scene, centres_m: np.ndarray) -> None:
    """Grains at ``centres_m``, at rest."""
    for body, centre in zip(scene.grain_ids, centres_m):
        state = O.bodies[body].state
        state.pos = tuple(float(x) for x in centre)
        state.vel = state.vel * 0.0
        state.angVel = state.angVel * 0.0


def place_walls(scene: Scene, faces_m: np.ndarray) -> None:
    """The six walls with their inner faces at ``faces_m``, thickness kept, at rest."""
    thickness = scene.wall_half_thickness_m
    for index, body in enumerate(scene.wall_ids):
        axis, sign = index // 2, (-1.0 if index % 2 == 0 else 1.0)
        state = O.bodies[body].state
        position = [0.0, 0.0, 0.0]
        position[axis] = float(faces_m[index]) + sign * thickness
        state.pos = tuple(position)
        state.vel = state.vel * 0.0


def place_cell(cell_m: np.ndarray) -> None:
    """The periodic cell's vectors (columns of ``cell_m``), not moving."""
    O.cell.velGrad = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    O.cell.hSize = tuple(tuple(float(x) for x in row) for row in cell_m)


def wall_contacts_with_the_law(scene: Scene) -> None:
    """Create every grain-wall contact of the placed state and give it the law's force before the first step. A wall
    contact that the collider creates carries Ip2's sphere-sphere Hertz (R* = R/2, 0.71 of the rigid wall's force)
    until the law adapter's next update, 50 steps later: the servo then pushes the walls in by ~1e-4 R, the wall
    overlap at 100 kPa, and the kick leaves a near-jamming packing at a saddle (measured, N = 300: K0 at a tenth of
    effective-medium theory's and a negative eigenvalue, against 0.75 and a stable state at every later level)."""
    faces = wall_faces_m(scene)
    centres = grain_positions_m(scene)
    for index, wall in enumerate(scene.wall_ids):
        axis, sign = index // 2, (-1.0 if index % 2 == 0 else 1.0)
        gaps = sign * (faces[index] - centres[:, axis])
        for grain in np.nonzero(gaps < scene.radii_m)[0]:
            utils.createInteraction(wall, scene.grain_ids[grain])
    scene.adapter.update()


def _materials(scene: Scene) -> tuple[float, float]:
    return scene.run.young_modulus_pa, scene.run.material.poisson_ratio


def _applied(scene: Scene, minimum: Any, stress_pa: float) -> dict[str, Any]:
    """Write ``minimum`` into YADE (grains, and walls or cell), drop the contacts (the collider finds them again
    with the stiffness of this stress) and return the record of what was done."""
    if not minimum.converged:
        raise RuntimeError(f"the enthalpy minimisation did not converge at {stress_pa:g} Pa: {minimum.message}")
    if scene.periodic:
        scene.servo.dead = True
        place_cell(minimum.cell_m)
    else:
        place_walls(scene, minimum.walls_m)
        scene.servo.updatePorosity = True
    place_grains(scene, minimum.centres_m)
    O.interactions.clear()
    match_new_contact_stiffness(scene, stress_pa)
    if not scene.periodic:
        wall_contacts_with_the_law(scene)
    return {"minimisation_iterations": list(minimum.iterations), "minimisation_evaluations": minimum.evaluations,
            "minimisation_force_residual": minimum.force_residual, "solid_fraction": minimum.solid_fraction}


def minimise_gas(scene: Scene, stress_pa: float) -> dict[str, Any]:
    """The preparation (``packing.compaction = "enthalpy_minimisation"``): the makeCloud gas, in its cube or its
    walls, compressed to the jammed enthalpy minimum at ``stress_pa`` (:func:`minimise_enthalpy`,
    :func:`minimise_walled_enthalpy`). The radii stay the case's. Returns the preparation record."""
    started = time.perf_counter()
    scene.progress.say(f"minimising the enthalpy of {len(scene.grain_ids)} grains at {stress_pa:.3g} Pa")
    centres = grain_positions_m(scene)
    young, poisson = _materials(scene)
    if scene.periodic:
        side = float(matrix_of(O.cell.hSize)[0, 0])
        minimum = minimise_enthalpy(centres, scene.radii_m, side, young, poisson, stress_pa)
    else:
        half = wall_faces_m(scene)[1::2]
        minimum = minimise_walled_enthalpy(centres, scene.radii_m, half, young, poisson, stress_pa)
    done = _applied(scene, minimum, stress_pa)
    return {"compaction": "enthalpy_minimisation", "growth_steps": 0, "compaction_steps": 0,
            "compaction_seconds": time.perf_counter() - started, "preparation_stress_pa": stress_pa,
            "preparation_friction_deg": scene.run.packing.preparation_friction_deg,
            "porosity_after_compaction": 1.0 - done.pop("solid_fraction"), **done}


def relax_to_level(scene: Scene, stress_pa: float) -> dict[str, Any]:
    """The next level (``numerics.level_approach = "enthalpy_minimisation"``): from the scene's state, the nearest
    enthalpy minimum at ``stress_pa`` with the grains and the walls or the cell free (:func:`relax_in_cell`,
    :func:`relax_in_walls`). Returns the minimiser's record."""
    centres = grain_positions_m(scene)
    young, poisson = _materials(scene)
    if scene.periodic:
        minimum = relax_in_cell(centres, scene.radii_m, matrix_of(O.cell.hSize), young, poisson, stress_pa)
    else:
        minimum = relax_in_walls(centres, scene.radii_m, wall_faces_m(scene), young, poisson, stress_pa)
    return _applied(scene, minimum, stress_pa)
