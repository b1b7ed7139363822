"""Synthetic packings in six walls for :mod:`analysis.stiffness_matrix`: contact arrays from a contact law,
exact lattice states, a Newton equilibrium solver and the finite-difference moduli it gives (pure NumPy/SciPy).

The box is centred on the origin, its walls at +-L_a/2 (inward normals
:data:`analysis.stiffness_matrix.WALL_NORMALS`). Contact lists are fixed (a contact that opens keeps its
entry with zero force and stiffness). With lateral extension (the Poisson-corrected law) the forces are the
fixed point F = F_law(delta + L(F)) at the geometry (iterated as the law adapter does, here to 1e-15) and k_n
is the law's tangent at delta + L; contacts whose geometric overlap is not positive carry nothing.

Newton's method on the grain force balance r(x) = sum of contact forces on each grain uses the frictionless
grain block of :func:`analysis.stiffness_matrix.assemble` *with* the geometric term (with lateral extension the
bordered system of :mod:`analysis.stiffness_lateral`), which is exactly -dr/dx for central forces: it converges quadratically, and the equilibrated state is the reference that the
kernel's tangent must reproduce by finite differences of wall strain (``finite_difference_moduli``).

:func:`random_packing` quenches a disordered packing (Hertz energy, L-BFGS) for tests and timings.
``python3 -m benchmarks.stiffness_kernel`` times the kernel on jittered FCC and random packings (N = 300, 1000).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse.linalg as spla
from scipy.optimize import minimize
from scipy.spatial import cKDTree

from analysis import fabric, single_grain
from analysis import stiffness_matrix as kernel
from analysis.contact import hertz
from analysis.contact.lateral_extension import LateralCoupling, onset_offset
from analysis.contact.law import ContactLaw
from analysis.stiffness_lateral import law_lateral_extension

SELF_CONSISTENT_CHANGE = 1e-15  # relative force change that ends the lateral-extension fixed point
ROUNDING_FLOOR = 1e-13  # below it a change that stops decreasing is rounding: the fixed point is reached
SELF_CONSISTENT_ITERATIONS = 200

SQRT2 = float(np.sqrt(2.0))


@dataclass(frozen=True)
class Packing:
    """Geometry of a packing in a box centred on the origin, with its (fixed) contact lists."""
    centres_m: np.ndarray  # (n, 3)
    radii_m: np.ndarray  # (n,)
    box_sides_m: np.ndarray  # (3,)
    pairs: np.ndarray  # (m, 2)
    wall_contacts: np.ndarray  # (w, 2) grain, wall index
    free: np.ndarray | None = None  # (n,) grains :func:`equilibrate` moves (default all; rattlers stay put)

    def compressed(self, strain: np.ndarray) -> "Packing":
        """The box shortened by eps_a (compression positive), grain centres moved affinely (a start point)."""
        factor = 1.0 - np.asarray(strain, dtype=float)
        return replace(self, centres_m=self.centres_m * factor, box_sides_m=self.box_sides_m * factor)


def contacts_from_law(law: ContactLaw, packing: Packing, tangential_ratio: float | None = None,
                      shear_forces_n: np.ndarray | None = None,
                      friction_coefficient: float | None = None) -> kernel.PackingContacts:
    """Contact arrays of a packing: overlaps from the geometry, f and k_n = df/d(delta) from the law (zero for
    an open contact; with lateral extension the self-consistent forces and the tangent at delta + L, module
    docstring); k_t = ``tangential_ratio`` * k_n if given (YADE's Mindlin ratio is
    :func:`analysis.contact.tangential.mindlin_stiffness_ratio`); ``friction_coefficient`` mu for every contact."""
    centres, radii = packing.centres_m, packing.radii_m
    pairs = np.asarray(packing.pairs, dtype=np.intp).reshape(-1, 2)
    branch = centres[pairs[:, 1]] - centres[pairs[:, 0]]
    length = np.linalg.norm(branch, axis=1)
    r1, r2 = radii[pairs[:, 0]], radii[pairs[:, 1]]
    overlap = np.clip(r1 + r2 - length, 0.0, None)
    walls = np.asarray(packing.wall_contacts, dtype=np.intp).reshape(-1, 2)
    grains, index = walls[:, 0], walls[:, 1]
    axis, sign = index // 2, np.where(index % 2 == 0, -1.0, 1.0)
    distance = packing.box_sides_m[axis] / 2.0 - sign * centres[grains, axis]
    wall_overlap = np.clip(radii[grains] - distance, 0.0, None)
    normals = branch / length[:, None]
    overlaps = np.r_[overlap, wall_overlap]
    radius = np.r_[r1, radii[grains]]
    partner = np.r_[r2, np.full(len(grains), np.inf)]
    lateral = None
    if law.lateral_extension:
        force, stiffness, offsets = _self_consistent(law, packing, normals, overlaps, radius, partner)
        lateral, _ = law_lateral_extension(law.young_pa, law.poisson, law.lateral_extension_source,
                                           law.lateral_extension_onset, overlaps, offsets)
    else:
        force, stiffness = law_forces_and_stiffnesses(law, overlaps, radius, partner)
    m = len(pairs)
    tangential = None if tangential_ratio is None else tangential_ratio * stiffness[:m]
    friction = None if friction_coefficient is None else np.full(m, float(friction_coefficient))
    return kernel.PackingContacts(centres, radii, pairs, normals, force[:m], stiffness[:m], length, grains,
                                  index, force[m:], stiffness[m:], np.asarray(packing.box_sides_m, dtype=float),
                                  tangential, shear_forces_n, friction, None, lateral)


def _self_consistent(law, packing, normals, overlaps, radius, partner, guess=None):
    """Forces F = F_law(delta + L(F)) (0 where delta <= 0), the law tangent at delta + L and the offsets L (before the
    law's onset, lateral_extension.onset_offset), by fixed-point iteration from the pair-law forces (the law adapter's
    iteration, to SELF_CONSISTENT_CHANGE or the rounding floor)."""
    n = len(packing.radii_m)
    pairs = np.asarray(packing.pairs, dtype=np.intp).reshape(-1, 2)
    walls = np.asarray(packing.wall_contacts, dtype=np.intp).reshape(-1, 2)
    body1 = np.r_[pairs[:, 0], walls[:, 0]]
    body2 = np.r_[pairs[:, 1], n + walls[:, 1]]
    contact_normals = np.vstack([normals, kernel.WALL_NORMALS[walls[:, 1]]])
    coupling = LateralCoupling(body1, body2, contact_normals, np.r_[packing.radii_m, np.ones(6)],
                               np.r_[np.ones(n, dtype=bool), np.zeros(6, dtype=bool)], law.young_pa, law.poisson,
                               law.lateral_extension_source)
    closed = overlaps > 0
    force, stiffness = law_forces_and_stiffnesses(law, overlaps, radius, partner) if guess is None else (guess, None)
    previous = np.inf
    for _ in range(SELF_CONSISTENT_ITERATIONS):
        offsets = coupling.offsets(force)
        law_overlap = overlaps + onset_offset(offsets, overlaps, law.lateral_extension_onset)
        updated, stiffness = law_forces_and_stiffnesses(law, np.where(closed, law_overlap, 0.0), radius, partner, force)
        change = np.max(np.abs(updated - force), initial=0.0) / max(float(np.mean(np.abs(updated))), 1e-300)
        force = updated
        if change <= SELF_CONSISTENT_CHANGE or (change < ROUNDING_FLOOR and change >= previous):
            return force, stiffness, offsets
        previous = change
    raise RuntimeError(f"lateral-extension fixed point not reached (last relative change {change:.2g})")


def law_forces_and_stiffnesses(law: ContactLaw, overlap: np.ndarray, radius: np.ndarray, partner: np.ndarray,
                               guess: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(force [N], tangent dF/d delta [N/m]) of ``law`` per contact, zero where the overlap is not positive."""
    force, stiffness = np.zeros(len(overlap)), np.zeros(len(overlap))
    closed = overlap > 0
    if closed.any():
        f, k = law.normal_force_and_stiffness(overlap[closed], radius[closed], partner[closed],
                                              force_guess_n=None if guess is None else guess[closed])
        force[closed], stiffness[closed] = f, k
    return force, stiffness


def grain_forces(contacts: kernel.PackingContacts) -> np.ndarray:
    """(n, 3) net force on each grain [N]: -f n on grain 1, +f n on grain 2, f_w n_w from a wall."""
    net = np.zeros((len(contacts.radii_m), 3))
    pair_force = contacts.forces_n[:, None] * contacts.normals
    np.add.at(net, contacts.pairs[:, 1], pair_force)
    np.add.at(net, contacts.pairs[:, 0], -pair_force)
    np.add.at(net, contacts.wall_grains, contacts.wall_forces_n[:, None] * kernel.WALL_NORMALS[contacts.wall_index])
    return net


def equilibrate(law: ContactLaw, packing: Packing, tolerance: float = 1e-10, max_iterations: int = 40,
                free: np.ndarray | None = None) -> Packing:
    """Grain centres in force balance at fixed walls (Newton on the ``free`` grains, default ``packing.free`` or
    all; the others, e.g. rattlers, stay put): max |net force on a free grain| <= ``tolerance`` * mean force."""
    centres = packing.centres_m.copy()
    free = packing.free if free is None else free
    free = np.ones(len(packing.radii_m), dtype=bool) if free is None else np.asarray(free, dtype=bool)
    for _ in range(max_iterations):
        state = replace(packing, centres_m=centres)
        contacts = contacts_from_law(law, state)
        net = grain_forces(contacts)[free]
        scale = np.mean(np.r_[contacts.forces_n, contacts.wall_forces_n])
        if np.max(np.abs(net)) <= tolerance * scale:
            return state
        system = kernel.assemble(contacts, geometric=True, mechanical=free)
        rhs = np.r_[net.ravel(), np.zeros(system.matrix.shape[0] - system.dofs)]
        step = spla.spsolve(system.matrix.tocsc(), rhs)[:system.dofs]
        centres[free] = centres[free] + step.reshape(-1, 3)
    raise RuntimeError(f"equilibrium not reached in {max_iterations} Newton steps "
                       f"(max net force {np.max(np.abs(net)) / scale:.2g} of the mean contact force)")


def finite_difference_moduli(law: ContactLaw, packing: Packing, strain: float = 1e-6) -> np.ndarray:
    """(3, 3) M_ab = d sigma_a / d eps_b by central differences of re-equilibrated states [Pa]."""
    modulus = np.zeros((3, 3))
    for b in range(3):
        stresses = []
        for sign in (1.0, -1.0):
            eps = np.zeros(3)
            eps[b] = sign * strain
            state = equilibrate(law, packing.compressed(eps))
            stresses.append(kernel.wall_stress_pa(contacts_from_law(law, state)))
        modulus[:, b] = (stresses[0] - stresses[1]) / (2.0 * strain)
    return modulus


def simple_cubic(law: ContactLaw, force_n: float, radius_m: float, cells: int) -> Packing:
    """k^3 SC lattice with every contact at force F: wall overlap delta_w(F), pair overlap delta_gg(F), side
    s = 2kR - 2 delta_w - (k - 1) delta_gg (as :func:`analysis.lattice.simple_cubic_state`); in equilibrium.
    With lateral extension every grain has six orthogonal contacts at F, so L = 2U(F) at a wall and 4U(F)
    at a pair, subtracted from the law overlaps. ``cells`` = 1 is the single grain in six walls."""
    offset = single_grain.lateral_offset_six_walls(law, force_n, radius_m)
    wall_overlap = float(law.overlap_from_force(force_n, radius_m)) - offset
    pair_overlap = float(law.overlap_from_force(force_n, radius_m, radius_m)) - 2.0 * offset
    side = 2 * cells * radius_m - 2 * wall_overlap - (cells - 1) * pair_overlap
    line = -side / 2 + radius_m - wall_overlap + np.arange(cells) * (2 * radius_m - pair_overlap)
    centres = np.array([(x, y, z) for x in line for y in line for z in line])
    index = np.arange(cells ** 3).reshape(cells, cells, cells)
    pairs = np.concatenate([np.stack([np.take(index, range(cells - 1), axis=a).ravel(),
                                      np.take(index, range(1, cells), axis=a).ravel()], axis=1) for a in range(3)])
    walls = [(int(g), 2 * a + s) for a in range(3) for s, layer in ((0, 0), (1, cells - 1))
             for g in np.take(index, layer, axis=a).ravel()]
    return Packing(centres, np.full(cells ** 3, radius_m), np.full(3, side), pairs, np.array(walls))


def fcc(law: ContactLaw, layers: tuple[int, int, int], radius_m: float, overlap_ratio: float,
        radius_jitter: float = 0.0, seed: int = 0) -> Packing:
    """FCC with cube faces on the walls, ``layers`` (i, j, l) site layers along x, y, z (sites i + j + l even,
    nearest-neighbour spacing 2R(1 - overlap_ratio/2), outer layers overlapping the walls by overlap_ratio R),
    radii R (1 + radius_jitter U(-1, 1)), then equilibrated at those walls."""
    rng = np.random.default_rng(seed)
    distance = 2.0 * radius_m * (1.0 - overlap_ratio / 2.0)
    grid = np.stack(np.meshgrid(*[np.arange(k) for k in layers], indexing="ij"), axis=-1).reshape(-1, 3)
    sites = grid[grid.sum(axis=1) % 2 == 0].astype(float)
    spacing = distance / SQRT2
    sides = (np.asarray(layers) - 1) * spacing + 2 * radius_m * (1 - overlap_ratio)
    centres = sites * spacing - (np.asarray(layers) - 1) * spacing / 2.0
    radii = radius_m * (1.0 + radius_jitter * rng.uniform(-1.0, 1.0, len(centres)))
    pairs = cKDTree(centres).query_pairs(2.0 * radii.max(), output_type="ndarray")
    pairs = pairs[np.linalg.norm(centres[pairs[:, 1]] - centres[pairs[:, 0]], axis=1)
                  < radii[pairs[:, 0]] + radii[pairs[:, 1]]]
    walls = [(int(g), 2 * a + s) for a in range(3) for s in (0, 1)
             for g in np.flatnonzero(sides[a] / 2 - (2 * s - 1) * centres[:, a] < radii)]
    return equilibrate(law, Packing(centres, radii, sides, pairs, np.array(walls)))


def _hertz_energy_and_forces(centres, radii, sides, coefficient_pair, coefficient_wall):
    """Hertz energy U = sum (2/5) c delta^(5/2) [J] and the net grain forces (= -dU/dx) [N] of a configuration."""
    pairs = cKDTree(centres).query_pairs(2.0 * radii.max(), output_type="ndarray")
    branch = centres[pairs[:, 1]] - centres[pairs[:, 0]]
    length = np.linalg.norm(branch, axis=1)
    overlap = radii[pairs[:, 0]] + radii[pairs[:, 1]] - length
    touching = overlap > 0
    pairs, branch, length, overlap = pairs[touching], branch[touching], length[touching], overlap[touching]
    c = coefficient_pair(radii[pairs[:, 0]], radii[pairs[:, 1]])
    force = c * overlap ** 1.5
    net = np.zeros_like(centres)
    vector = (force / length)[:, None] * branch
    np.add.at(net, pairs[:, 1], vector)
    np.add.at(net, pairs[:, 0], -vector)
    energy = 0.4 * np.sum(c * overlap ** 2.5)
    for axis in range(3):
        for sign in (-1.0, 1.0):
            wall_overlap = radii - (sides[axis] / 2 - sign * centres[:, axis])
            touching = wall_overlap > 0
            cw = coefficient_wall(radii[touching])
            net[touching, axis] -= sign * cw * wall_overlap[touching] ** 1.5
            energy += 0.4 * np.sum(cw * wall_overlap[touching] ** 2.5)
    return energy, net


def random_packing(law: ContactLaw, grains: int, radius_m: float, solid_fraction: float,
                   polydispersity: float = 0.2, seed: int = 0, max_iterations: int = 20000) -> Packing:
    """A disordered frictionless packing in a cubic box: radii R (1 + polydispersity U(-1, 1)), random centres,
    quenched by L-BFGS on the Hertz energy (the law's E, nu) to the nearest energy minimum at this solid fraction
    (O'Hern et al. 2003's protocol, Hertz instead of harmonic), then :func:`equilibrate` with the law itself on
    the fixed contact list (contacts within 1e-3 R of touching included), the rattlers of the quenched state
    (fewer than 4 force-carrying contacts, repeatedly) held in place. Needs a solid fraction above jamming."""
    rng = np.random.default_rng(seed)
    radii = radius_m * (1.0 + polydispersity * rng.uniform(-1.0, 1.0, grains))
    side = (4.0 / 3.0 * np.pi * np.sum(radii ** 3) / solid_fraction) ** (1.0 / 3.0)
    sides = np.full(3, side)
    centres = rng.uniform(-1.0, 1.0, (grains, 3)) * (side / 2 - radii[:, None])
    pair_coefficient = lambda r1, r2: hertz.force_coefficient(r1, law.young_pa, law.poisson, r2)  # noqa: E731
    wall_coefficient = lambda r: hertz.force_coefficient(r, law.young_pa, law.poisson)  # noqa: E731
    scale = float(pair_coefficient(radius_m, radius_m)) * radius_m ** 2.5

    def objective(flat):  # positions in units of R, energy in units of c R^(5/2)
        energy, net = _hertz_energy_and_forces(flat.reshape(-1, 3) * radius_m, radii, sides, pair_coefficient,
                                               wall_coefficient)
        return energy / scale, -net.ravel() * radius_m / scale

    quench = minimize(objective, centres.ravel() / radius_m, jac=True, method="L-BFGS-B",
                      options={"maxiter": max_iterations, "gtol": 1e-13, "ftol": 1e-15, "maxcor": 30})
    centres = quench.x.reshape(-1, 3) * radius_m
    near = cKDTree(centres).query_pairs(2.0 * radii.max(), output_type="ndarray")
    gap = np.linalg.norm(centres[near[:, 1]] - centres[near[:, 0]], axis=1) - radii[near].sum(axis=1)
    walls = [(int(g), 2 * a + s) for a in range(3) for s in (0, 1)
             for g in np.flatnonzero(sides[a] / 2 - (2 * s - 1) * centres[:, a] - radii < 1e-3 * radius_m)]
    walls = np.array(walls, dtype=np.intp).reshape(-1, 2)
    wall_gap = np.array([sides[w // 2] / 2 - (2 * (w % 2) - 1) * centres[g, w // 2] - radii[g] for g, w in walls])
    mechanical = fabric.mechanical_grains(grains, near[gap < 0], walls[wall_gap < 0, 0])
    return equilibrate(law, Packing(centres, radii, sides, near[gap < 1e-3 * radius_m], walls, mechanical))
