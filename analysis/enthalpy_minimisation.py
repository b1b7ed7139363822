"""A jammed packing at a given stress by minimising its enthalpy: frictionless Hertz spheres in a periodic cell whose
shape is free, or in six walls each free (pure functions and a pair-list cache; no YADE).

O'Hern, Silbert, Liu & Nagel (2003, Phys. Rev. E 68, 011306) make jammed packings of frictionless spheres by
minimising the elastic energy of random positions (conjugate gradients); at a fixed pressure p instead of a fixed
volume, and with the cell's shape among the unknowns, the minimum of the enthalpy

    H = U + p V,    U = sum over contacts (2/5) K_H delta^(5/2)    (so that dU/d delta = F = K_H delta^(3/2),
                                                                    Hertz, Johnson 1985 Eq. 4.23)

is a packing whose stress is p I exactly, shear components included, and which is stable against every
displacement of the grains and every deformation of the cell (Dagois-Bohy, Tighe, Simon, Henkes & van Hecke 2012,
Phys. Rev. Lett. 109, 095703: "shear-stabilised" packings). In six walls V = (x+ - x-)(y+ - y-)(z+ - z-) and the
minimum puts p times its face's area on every wall, as the walls' stress servo does. That is the state the
controllers and the stability test (``yade_scripts/cell.py``) reach by damped dynamics only after a long creep near
jamming (benchmarks/results/periodic_notes.md: 140 k steps at N = 1000, no settled state in 35 min at N = 4000).

Periodic unknowns: the grain positions y in a reference cell H0 (a cube for a gas, the last level's cell for the next
level) and the components of an upper-triangular cell strain eps (no rotation; one isotropic strain while a gas is
compressed, then all six); the cell is (I + eps) H0, a grain's position x = (I + eps) y and a branch vector
r = (I + eps)(y_j - y_i - H0 k), k the nearest image. The gradient is analytic:

    dH/dy_j = (I + eps)^T dU/dr,    dU/dr = -F r / |r|,
    dH/deps = sum dU/dr (y_j - y_i - H0 k)^T + p V (I + eps)^-T.

Walled unknowns: the positions and the six walls' inner faces; a grain touches a wall with the overlap R - |x_a - w|.

The minimiser is scipy's L-BFGS-B. Lengths are scaled by the mean radius, stresses by Young's modulus E, forces by
E Rmean^2; the cell strain is carried as L0 eps, L0 = det(H0)^(1/3) (a length, so its curvature is of the order of a
grain's). The periodic enthalpy is written with V - V0 (``expm1``) so its changes are not lost against p V0.

Units at the interface: m, Pa, N.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import optimize
from scipy.spatial import cKDTree

from analysis.contact import hertz

UPPER = np.triu_indices(3)  # the six components of the upper-triangular cell strain
ISOTROPIC = np.array([[1.0, 0.0, 0.0, 1.0, 0.0, 1.0]])  # eps = e I, in UPPER order
FREE_SHAPE = np.eye(6)
PAIR_SKIN = 0.1  # the pair list holds pairs within (2 + PAIR_SKIN) Rmax; rebuilt when anything moved half the skin
HISTORY = 20  # L-BFGS correction pairs (scipy's maxcor)
NEAR_JAMMING_PHI_Z = 3.9  # solid fraction x coordination near jamming: the mean contact force is 4 pi p R^2 / (phi Z)


@dataclass(frozen=True)
class MinimisedPacking:
    """The minimum found: centres in the cell [m], the cell matrix H (cell vectors as columns) [m], the stress it
    carries and how the minimiser got there."""

    centres_m: np.ndarray  # (n, 3), x = H s with s in [0, 1)^3
    cell_m: np.ndarray  # (3, 3) upper triangular
    pairs: np.ndarray  # (m, 2) the touching grains
    image_shifts: np.ndarray  # (m, 3) integer: branch = x2 + H shift - x1 (YADE's cellDist)
    forces_n: np.ndarray  # (m,) Hertz normal forces
    stiffness_n_per_m: np.ndarray  # (m,) dF/d delta
    pressure_pa: float  # the mean stress of the contact forces, sum F |r| / (3 V)
    shear_stress_ratio: float  # largest |sigma_ij| / p off the diagonal
    contacts: int
    solid_fraction: float
    force_residual: float  # largest |net force on a grain| / mean contact force
    iterations: tuple[int, int]  # isotropic compression, then the free cell shape
    evaluations: int
    seconds: float
    converged: bool
    message: str


def hertz_pair_energy(overlap: ArrayLike, force_coefficient: ArrayLike) -> np.ndarray:
    """U = (2/5) K_H delta^(5/2), the elastic energy of a Hertz contact (integral of F = K_H delta^(3/2); Johnson
    1985 Eq. 4.23); zero for delta <= 0. Any consistent units."""
    delta = np.clip(np.asarray(overlap, dtype=float), 0.0, None)
    return 0.4 * np.asarray(force_coefficient, dtype=float) * delta ** 2.5


class PeriodicHertzEnthalpy:
    """H(z) and its gradient for the unknowns z = (y (3n), q (k)), eps[UPPER] = basis^T q / L0, in the scaled units
    of the module docstring; y are positions in the reference cell H0 (any shape: a cube for a gas, the last
    level's cell for the next level), the cell is (I + eps) H0 and L0 = det(H0)^(1/3).

    Keeps a pair list (cKDTree on the wrapped fractional positions H0^-1 y, periodic box 1) with a skin, rebuilt when
    the positions or the cell have moved by a quarter of the skin since it was built. Nearest images are taken in
    fractional coordinates: right while the cell is not sheared by more than a few per cent (the upper-triangular
    strain of a jammed packing's shear stresses is ~1e-3)."""

    def __init__(self, radii: np.ndarray, reference_cell: np.ndarray, pressure: float, poisson: float,
                 strain_basis: np.ndarray = FREE_SHAPE) -> None:
        self.radii, self.pressure, self.poisson = radii, pressure, poisson
        self.reference_cell = np.asarray(reference_cell, dtype=float)
        self.inverse_reference = np.linalg.inv(self.reference_cell)
        self.reference_volume = float(abs(np.linalg.det(self.reference_cell)))
        self.side = self.reference_volume ** (1.0 / 3.0)
        self.strain_basis = strain_basis  # (k, 6): the cell's k unknowns
        self.count = len(radii)
        self.largest_radius = float(np.max(radii))
        self._pairs: tuple[np.ndarray, ...] | None = None
        self.pair_builds = 0

    def unpack(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Reference positions (n, 3) and the deformation I + eps of the cell."""
        strain = np.zeros((3, 3))
        strain[UPPER] = self.strain_basis.T @ z[3 * self.count:] / self.side
        return z[:3 * self.count].reshape(self.count, 3), np.eye(3) + strain

    def pairs(self, positions: np.ndarray, deformation: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Candidate pairs (i, j) and their Hertz coefficients, from the cached list while it is valid."""
        if self._pairs is not None:
            moved = np.abs(positions - self._pairs[0]).max() + np.abs(deformation - self._pairs[1]).max() * self.side
            if moved < 0.25 * PAIR_SKIN * self.largest_radius:
                return self._pairs[2], self._pairs[3], self._pairs[4]
        cell = deformation @ self.reference_cell
        shrink = float(np.linalg.svd(cell, compute_uv=False).min())
        fractional = np.mod(positions @ self.inverse_reference.T, 1.0)
        tree = cKDTree(fractional, boxsize=1.0)
        found = tree.query_pairs((2.0 + PAIR_SKIN) * self.largest_radius / shrink, output_type="ndarray")
        first, second = found[:, 0], found[:, 1]
        # scaled units: E = 1, R in mean radii; K_H of two grains of the same material
        coefficient = hertz.force_coefficient(self.radii[first], 1.0, self.poisson, self.radii[second])
        self._pairs = (positions.copy(), deformation.copy(), first, second, coefficient)
        self.pair_builds += 1
        return first, second, coefficient

    def contacts(self, z: np.ndarray) -> dict[str, np.ndarray]:
        """The touching pairs at z: indices, reference branch vectors, branch vectors, distances, forces."""
        positions, deformation = self.unpack(z)
        first, second, coefficient = self.pairs(positions, deformation)
        fractional = (positions[second] - positions[first]) @ self.inverse_reference.T
        reference = (fractional - np.round(fractional)) @ self.reference_cell.T
        branch = reference @ deformation.T
        distance = np.sqrt(np.einsum("ij,ij->i", branch, branch))
        overlap = self.radii[first] + self.radii[second] - distance
        touching = overlap > 0.0
        overlap, coefficient = overlap[touching], coefficient[touching]
        return {"first": first[touching], "second": second[touching], "reference": reference[touching],
                "branch": branch[touching], "distance": distance[touching], "overlap": overlap,
                "force": coefficient * overlap ** 1.5, "energy": hertz_pair_energy(overlap, coefficient),
                "deformation": deformation}

    def __call__(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        found = self.contacts(z)
        deformation = found["deformation"]
        along = -(found["force"] / found["distance"])[:, None] * found["branch"]  # dU/dr
        on_second = along @ deformation
        gradient_positions = np.empty((self.count, 3))
        for axis in range(3):
            gradient_positions[:, axis] = (np.bincount(found["second"], on_second[:, axis], self.count)
                                           - np.bincount(found["first"], on_second[:, axis], self.count))
        diagonal = np.diag(deformation)  # I + eps upper triangular: det = product of the diagonal
        volume_ratio = float(np.prod(diagonal))
        volume_change = self.reference_volume * float(np.expm1(np.sum(np.log1p(diagonal - 1.0))))
        gradient_strain = along.T @ found["reference"] \
            + self.pressure * self.reference_volume * volume_ratio * np.linalg.inv(deformation).T
        value = float(np.sum(found["energy"])) + self.pressure * volume_change
        return value, np.concatenate([gradient_positions.ravel(),
                                      self.strain_basis @ gradient_strain[UPPER] / self.side])


WALL_AXES = np.repeat(np.arange(3), 2)  # wall coordinates w = (x-, x+, y-, y+, z-, z+)
WALL_SIDES = np.tile([-1.0, 1.0], 3)  # -1: the lower wall of its axis, its inner face at w; +1 the upper
WALLS_TOGETHER = -WALL_SIDES[None, :]  # one unknown moving the six walls in together (the gas's compression)
WALLS_FREE = np.eye(6)


class WalledHertzEnthalpy:
    """H(z) = U + p (V - V0) and its gradient for frictionless Hertz spheres in six rigid frictionless walls, the
    unknowns z = (x (3n), q (k)), the walls' inner faces w = w0 + basis^T q / N^(1/3), V = prod (w+ - w-). A sphere touches a
    wall with the overlap R - |x_a - w|, the Hertz law of a sphere on a rigid plane (R* = R, E* = E / (1 - nu^2));
    at the minimum each wall carries p times its face's area, as the walls' stress servo holds it."""

    def __init__(self, radii: np.ndarray, walls: np.ndarray, pressure: float, poisson: float,
                 wall_basis: np.ndarray = WALLS_FREE) -> None:
        self.radii, self.walls, self.pressure, self.poisson = radii, np.asarray(walls, float), pressure, poisson
        self.wall_basis = wall_basis
        self.count = len(radii)
        self.largest_radius = float(np.max(radii))
        # a wall is pressed by ~N^(2/3) grains, so its curvature is ~N^(2/3) a grain's: its unknown is its move times
        # N^(1/3), which puts both on one scale for L-BFGS-B (N = 1000 walls: 105 k iterations unscaled)
        self.wall_scale = float(self.count) ** (1.0 / 3.0)
        self.lengths0 = self.walls[1::2] - self.walls[0::2]
        self.volume0 = float(np.prod(self.lengths0))
        self.wall_coefficient = hertz.force_coefficient(radii, 1.0, poisson)
        self._pairs: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self.pair_builds = 0

    def unpack(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (n, 3) and the six wall coordinates."""
        return z[:3 * self.count].reshape(self.count, 3), self.walls + self.wall_moves(z)

    def wall_moves(self, z: np.ndarray) -> np.ndarray:
        """(6,) the walls' moves from their start, basis^T q / N^(1/3)."""
        return self.wall_basis.T @ z[3 * self.count:] / self.wall_scale

    def pairs(self, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._pairs is not None and np.abs(positions - self._pairs[0]).max() < 0.25 * PAIR_SKIN * \
                self.largest_radius:
            return self._pairs[1], self._pairs[2], self._pairs[3]
        found = cKDTree(positions).query_pairs((2.0 + PAIR_SKIN) * self.largest_radius, output_type="ndarray")
        first, second = found[:, 0], found[:, 1]
        coefficient = hertz.force_coefficient(self.radii[first], 1.0, self.poisson, self.radii[second])
        self._pairs = (positions.copy(), first, second, coefficient)
        self.pair_builds += 1
        return first, second, coefficient

    def contacts(self, z: np.ndarray) -> dict[str, np.ndarray]:
        """Touching grain pairs (as :meth:`PeriodicHertzEnthalpy.contacts`) and grain-wall contacts."""
        positions, walls = self.unpack(z)
        first, second, coefficient = self.pairs(positions)
        branch = positions[second] - positions[first]
        distance = np.sqrt(np.einsum("ij,ij->i", branch, branch))
        overlap = self.radii[first] + self.radii[second] - distance
        touching = overlap > 0.0
        overlap, coefficient = overlap[touching], coefficient[touching]
        gaps = WALL_SIDES * (walls[None, :] - positions[:, WALL_AXES])  # (n, 6) centre-to-face distances
        grain, wall = np.nonzero(gaps < self.radii[:, None])
        wall_overlap = self.radii[grain] - gaps[grain, wall]
        wall_force = self.wall_coefficient[grain] * wall_overlap ** 1.5
        return {"first": first[touching], "second": second[touching], "branch": branch[touching],
                "distance": distance[touching], "overlap": overlap, "force": coefficient * overlap ** 1.5,
                "energy": hertz_pair_energy(overlap, coefficient), "wall_grain": grain, "wall": wall,
                "wall_overlap": wall_overlap, "wall_force": wall_force,
                "wall_energy": hertz_pair_energy(wall_overlap, self.wall_coefficient[grain]), "walls": walls}

    def __call__(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        found = self.contacts(z)
        along = -(found["force"] / found["distance"])[:, None] * found["branch"]  # dU/dr, r = x2 - x1
        gradient_positions = np.empty((self.count, 3))
        for axis in range(3):
            gradient_positions[:, axis] = (np.bincount(found["second"], along[:, axis], self.count)
                                           - np.bincount(found["first"], along[:, axis], self.count))
        # a wall pushes its grain inwards: dU/dx_a = F (sign of the wall's side); dU/dw = -F x the same sign
        push = found["wall_force"] * WALL_SIDES[found["wall"]]
        np.add.at(gradient_positions, (found["wall_grain"], WALL_AXES[found["wall"]]), push)
        moves = self.wall_moves(z)
        stretches = (moves[1::2] - moves[0::2]) / self.lengths0
        lengths = self.lengths0 * (1.0 + stretches)
        volume = float(np.prod(lengths))
        # V - V0 from the walls' moves, not as a difference of products: its changes near the minimum (~1e-20 of
        # E R^3) are far below the round-off of p V (2e-18 at N = 1000), where the line search then failed
        volume_change = self.volume0 * float(np.expm1(np.sum(np.log1p(stretches))))
        areas = np.repeat(volume / lengths, 2) * WALL_SIDES  # dV/dw
        gradient_walls = -np.bincount(found["wall"], push, 6) + self.pressure * areas
        value = float(np.sum(found["energy"]) + np.sum(found["wall_energy"])) + self.pressure * volume_change
        return value, np.concatenate([gradient_positions.ravel(),
                                      self.wall_basis @ gradient_walls / self.wall_scale])


def contact_stress(found: dict[str, np.ndarray], volume: float) -> np.ndarray:
    """sigma = sum F (r r^T / |r|) / V, compression positive (Love-Weber over the cell's contacts)."""
    weights = (found["force"] / found["distance"])[:, None, None]
    return np.sum(weights * found["branch"][:, :, None] * found["branch"][:, None, :], axis=0) / volume


def _minimise(enthalpy: PeriodicHertzEnthalpy, start: np.ndarray, tolerance: float,
              max_iterations: int) -> optimize.OptimizeResult:
    return optimize.minimize(enthalpy, start, jac=True, method="L-BFGS-B",
                             options={"maxiter": max_iterations, "maxfun": 2 * max_iterations, "ftol": 0.0,
                                      "gtol": tolerance, "maxcor": HISTORY})


def minimise_enthalpy(centres_m: ArrayLike, radii_m: ArrayLike, side_m: float, young_pa: float, poisson: float,
                      pressure_pa: float, force_tolerance: float = 3e-5, max_iterations: int = 400_000
                      ) -> MinimisedPacking:
    """Minimise H = U + p V of frictionless Hertz spheres (Young's modulus ``young_pa``, ``poisson``) in a periodic
    cell that starts as the cube [0, side)^3 holding ``centres_m`` (a gas), at ``pressure_pa``.

    Two stages: the cube's size alone (the gas is compressed isotropically until it jams at p: while it is a fluid
    its shear stiffness is zero and a free cell shape would drift, measured: 17 % off cubic from a gas at
    solid fraction 0.4), then the cell's six strains free as well (:func:`relax_in_cell`: the jammed packing's shear
    stresses, a few per cent of p in a cube, relax by a small shear). Each stage stops when L-BFGS-B's largest
    gradient component falls below ``force_tolerance`` x the mean contact force of a packing near jamming,
    4 pi p Rmean^2 / (phi Z) with phi Z ~ 0.635 x 6.1 (:data:`NEAR_JAMMING_PHI_Z`); the returned ``force_residual``
    is what was reached (the largest net force on a grain over the mean contact force)."""
    started = time.perf_counter()
    radii = np.asarray(radii_m, dtype=float)
    scale = float(np.mean(radii))
    pressure = pressure_pa / young_pa
    compression = PeriodicHertzEnthalpy(radii / scale, np.eye(3) * side_m / scale, pressure, poisson, ISOTROPIC)
    first = _minimise(compression, np.concatenate([(np.asarray(centres_m, dtype=float) / scale).ravel(), [0.0]]),
                      _tolerance(force_tolerance, pressure), max_iterations)
    positions, deformation = compression.unpack(first.x)
    cell = deformation @ compression.reference_cell
    return relax_in_cell(positions * scale, radii, cell * scale, young_pa, poisson, pressure_pa, force_tolerance,
                         max_iterations, first, started)


def relax_in_cell(centres_m: ArrayLike, radii_m: ArrayLike, cell_m: ArrayLike, young_pa: float, poisson: float,
                  pressure_pa: float, force_tolerance: float = 3e-5, max_iterations: int = 400_000,
                  compression: optimize.OptimizeResult | None = None, started: float | None = None
                  ) -> MinimisedPacking:
    """The enthalpy minimum at ``pressure_pa`` nearest a packing (``centres_m`` in the periodic cell ``cell_m``, its
    vectors as columns), the grain positions and the cell's six strains free: the next stress level of a
    frictionless Hertz packing, from the last (the quasi-static path of the enthalpy's local minimum, O'Hern et al.
    2003's energy minimisation at fixed pressure). ``compression`` and ``started``: the gas stage of
    :func:`minimise_enthalpy`, counted in the result."""
    started = time.perf_counter() if started is None else started
    radii = np.asarray(radii_m, dtype=float)
    scale = float(np.mean(radii))
    pressure = pressure_pa / young_pa
    shaping = PeriodicHertzEnthalpy(radii / scale, np.asarray(cell_m, dtype=float) / scale, pressure, poisson,
                                    FREE_SHAPE)
    start = np.concatenate([(np.asarray(centres_m, dtype=float) / scale).ravel(), np.zeros(6)])
    result = _minimise(shaping, start, _tolerance(force_tolerance, pressure), max_iterations)
    return _packing(shaping, result, compression, scale, young_pa, time.perf_counter() - started, force_tolerance)


def _gas_stage(compression: optimize.OptimizeResult | None) -> tuple[int, int, bool, str]:
    """(iterations, evaluations, success, message prefix) of the gas stage that a relaxation continues, if any."""
    if compression is None:
        return 0, 0, True, ""
    return int(compression.nit), int(compression.nfev), bool(compression.success), f"{compression.message}; "


def _tolerance(force_tolerance: float, pressure: float) -> float:
    """L-BFGS-B's gtol for a relative force residual (the mean contact force near jamming, scaled units)."""
    return force_tolerance * 4.0 * np.pi * pressure / NEAR_JAMMING_PHI_Z


def reached(force_residual: float, shear_ratio: float, pressure_error: float, force_tolerance: float) -> bool:
    """Whether a minimum is reached whatever L-BFGS-B says: at the round-off floor its line search can stop
    ("ABNORMAL_TERMINATION_IN_LNSRCH") with the forces and stresses balanced to ``force_tolerance`` already."""
    return max(force_residual, shear_ratio, pressure_error) <= force_tolerance


def _packing(enthalpy: PeriodicHertzEnthalpy, result: optimize.OptimizeResult,
             compression: optimize.OptimizeResult | None, scale: float, young_pa: float,
             seconds: float, force_tolerance: float) -> MinimisedPacking:
    before = _gas_stage(compression)
    found = enthalpy.contacts(result.x)
    positions, deformation = enthalpy.unpack(result.x)
    cell = deformation @ enthalpy.reference_cell
    volume = float(np.linalg.det(cell))
    stress = contact_stress(found, volume)
    pressure = float(np.trace(stress)) / 3.0
    unwrapped = positions @ enthalpy.inverse_reference.T  # fractional, not wrapped
    cells = np.floor(unwrapped)
    fractional = unwrapped - cells
    first, second = found["first"], found["second"]
    nearest = np.round((positions[second] - positions[first] - found["reference"]) @ enthalpy.inverse_reference.T)
    shifts = (cells[second] - cells[first] - nearest).astype(int)
    coefficient = found["force"] / np.clip(found["overlap"], 1e-300, None) ** 1.5
    net = result.jac[:3 * enthalpy.count].reshape(enthalpy.count, 3) @ np.linalg.inv(deformation)
    mean_force = float(np.mean(found["force"])) if len(found["force"]) else np.nan
    solid = float(np.sum(4.0 / 3.0 * np.pi * enthalpy.radii ** 3))
    off_diagonal = float(np.abs(stress[~np.eye(3, dtype=bool)]).max() / pressure)
    residual = float(np.abs(net).max() / mean_force)
    return MinimisedPacking(centres_m=fractional @ cell.T * scale, cell_m=cell * scale,
                            pairs=np.column_stack([first, second]), image_shifts=shifts,
                            forces_n=found["force"] * young_pa * scale ** 2,
                            stiffness_n_per_m=1.5 * coefficient * np.sqrt(found["overlap"]) * young_pa * scale,
                            pressure_pa=pressure * young_pa, shear_stress_ratio=float(off_diagonal),
                            contacts=len(found["force"]), solid_fraction=solid / volume,
                            force_residual=residual,
                            iterations=(before[0], int(result.nit)), evaluations=before[1] + int(result.nfev),
                            seconds=seconds,
                            converged=before[2] and (bool(result.success) or reached(
                                residual, off_diagonal, abs(pressure / enthalpy.pressure - 1.0), force_tolerance)),
                            message=f"{before[3]}{result.message}")


@dataclass(frozen=True)
class WalledMinimum:
    """The minimum found in six walls: centres [m], the walls' inner faces (x-, x+, y-, y+, z-, z+) [m], each wall's
    stress (its force over its face's area) [Pa] and how the minimiser got there."""

    centres_m: np.ndarray
    walls_m: np.ndarray
    wall_stresses_pa: np.ndarray
    contacts: int
    wall_contacts: int
    solid_fraction: float
    force_residual: float
    iterations: tuple[int, int]
    evaluations: int
    seconds: float
    converged: bool
    message: str


def minimise_walled_enthalpy(centres_m: ArrayLike, radii_m: ArrayLike, half_size_m: ArrayLike, young_pa: float,
                             poisson: float, pressure_pa: float, force_tolerance: float = 3e-5,
                             max_iterations: int = 400_000) -> WalledMinimum:
    """Minimise H = U + p V of frictionless Hertz spheres in six walls that start at +-``half_size_m`` around the
    origin: first the six walls moving in together (the gas compressed until it jams), then each wall free
    (:func:`relax_in_walls`); the stopping rule is :func:`minimise_enthalpy`'s."""
    started = time.perf_counter()
    radii = np.asarray(radii_m, dtype=float)
    scale = float(np.mean(radii))
    pressure = pressure_pa / young_pa
    walls = np.repeat(np.asarray(half_size_m, dtype=float) / scale, 2) * WALL_SIDES
    together = WalledHertzEnthalpy(radii / scale, walls, pressure, poisson, WALLS_TOGETHER)
    first = _minimise(together, np.concatenate([(np.asarray(centres_m, dtype=float) / scale).ravel(), [0.0]]),
                      _tolerance(force_tolerance, pressure), max_iterations)
    positions, walls = together.unpack(first.x)
    return relax_in_walls(positions * scale, radii, walls * scale, young_pa, poisson, pressure_pa, force_tolerance,
                          max_iterations, first, started)


def relax_in_walls(centres_m: ArrayLike, radii_m: ArrayLike, walls_m: ArrayLike, young_pa: float, poisson: float,
                   pressure_pa: float, force_tolerance: float = 3e-5, max_iterations: int = 400_000,
                   compression: optimize.OptimizeResult | None = None, started: float | None = None
                   ) -> WalledMinimum:
    """The enthalpy minimum at ``pressure_pa`` nearest a packing in six walls (inner faces ``walls_m``, x-, x+, y-,
    y+, z-, z+), grains and each wall free: :func:`relax_in_cell` for the walled box."""
    started = time.perf_counter() if started is None else started
    radii = np.asarray(radii_m, dtype=float)
    scale = float(np.mean(radii))
    pressure = pressure_pa / young_pa
    free = WalledHertzEnthalpy(radii / scale, np.asarray(walls_m, dtype=float) / scale, pressure, poisson,
                               WALLS_FREE)
    start = np.concatenate([(np.asarray(centres_m, dtype=float) / scale).ravel(), np.zeros(6)])
    second = _minimise(free, start, _tolerance(force_tolerance, pressure), max_iterations)
    before = _gas_stage(compression)
    found = free.contacts(second.x)
    positions, walls = free.unpack(second.x)
    lengths = walls[1::2] - walls[0::2]
    areas = np.repeat(np.prod(lengths) / lengths, 2)
    wall_stress = np.bincount(found["wall"], found["wall_force"], 6) / areas
    mean_force = float(np.mean(found["force"])) if len(found["force"]) else np.nan
    solid = float(np.sum(4.0 / 3.0 * np.pi * free.radii ** 3))
    residual = float(np.abs(second.jac[:3 * free.count]).max() / mean_force)
    stress_error = float(np.max(np.abs(wall_stress / pressure - 1.0)))
    return WalledMinimum(centres_m=positions * scale, walls_m=walls * scale, wall_stresses_pa=wall_stress * young_pa,
                         contacts=len(found["force"]), wall_contacts=len(found["wall_force"]),
                         solid_fraction=solid / float(np.prod(lengths)),
                         force_residual=residual,
                         iterations=(before[0], int(second.nit)), evaluations=before[1] + int(second.nfev),
                         seconds=time.perf_counter() - started,
                         converged=before[2] and (bool(second.success)
                                                  or reached(residual, 0.0, stress_error, force_tolerance)),
                         message=f"{before[3]}{second.message}")
