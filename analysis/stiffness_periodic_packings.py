"""Synthetic states in a periodic cell for :mod:`analysis.stiffness_periodic`: contacts with image shifts from
the geometry, contact arrays from a law, lattices (FCC, simple cubic), a quenched random packing, a Newton
equilibrium and the finite-difference stiffness it gives (pure NumPy/SciPy).

A state is grain centres, radii, the cell matrix H (columns the cell vectors, YADE's ``hSize``) and a fixed
contact list: (grain 1, grain 2, integer shift s of grain 2's image), branch l = x2 + H s - x1 (YADE's
``cellDist``). Contacts are found among the images x_j + H s, s in {-1, 0, 1}^3, so a cell may be smaller than
two grain diameters (one FCC conventional cell; one SC grain touching its own images). A contact that opens
keeps its entry with zero force. Newton's method on the grain force balance uses the frictionless grain block
of :func:`analysis.stiffness_assembly.assemble` with the geometric term (exactly -dr/dx for central forces,
with lateral extension the bordered system), the translations of grain 0 pinned (the periodic balance is
translation invariant); the cell is held. With lateral extension the forces are the fixed point
F = F_law(delta + L(F)) (:class:`analysis.contact.lateral_extension.LateralCoupling`, grains only).

:func:`random_periodic_packing` quenches a disordered packing by L-BFGS on the Hertz energy at a fixed solid
fraction (O'Hern et al. 2003's protocol, Hertz instead of harmonic), removes rattlers (fewer than 4
force-carrying contacts, repeatedly) and Newton-polishes the rest with the law.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import product

import numpy as np
import scipy.sparse.linalg as spla
from scipy.optimize import minimize
from scipy.spatial import cKDTree

from analysis import fabric
from analysis.contact import hertz
from analysis.contact.lateral_extension import LateralCoupling, onset_offset
from analysis.contact.law import ContactLaw
from analysis.stiffness_assembly import assemble
from analysis.stiffness_lateral import law_lateral_extension
from analysis.stiffness_packings import SELF_CONSISTENT_CHANGE, SELF_CONSISTENT_ITERATIONS, SQRT2, law_forces_and_stiffnesses
from analysis.stiffness_periodic import PeriodicContacts, love_weber_stress_pa, voigt_stress, voigt_strain_tensor

SHIFTS = np.array(list(product((-1, 0, 1), repeat=3)))


@dataclass(frozen=True)
class PeriodicPacking:
    """Geometry of a periodic packing with its (fixed) contact list."""
    centres_m: np.ndarray  # (n, 3)
    radii_m: np.ndarray  # (n,)
    cell_m: np.ndarray  # (3, 3) H, columns the cell vectors
    pairs: np.ndarray  # (m, 2)
    image_shifts: np.ndarray  # (m, 3) int

    def strained(self, voigt_strain: np.ndarray) -> "PeriodicPacking":
        """Cell and centres mapped by (I - eps) (compression positive, Voigt with engineering shears): the affine
        start of a strained state."""
        strain = sum(float(e) * voigt_strain_tensor(v) for v, e in enumerate(np.asarray(voigt_strain, float)))
        mapping = np.eye(3) - strain
        return replace(self, centres_m=self.centres_m @ mapping.T, cell_m=mapping @ self.cell_m)

    @property
    def solid_fraction(self) -> float:
        return float(4.0 / 3.0 * np.pi * np.sum(self.radii_m ** 3) / abs(np.linalg.det(self.cell_m)))


def image_contacts(centres_m: np.ndarray, radii_m: np.ndarray, cell_m: np.ndarray,
                   margin_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(pairs (m, 2), shifts (m, 3)) of every grain pair whose image distance |x2 + H s - x1| is below
    R1 + R2 + margin, s in {-1, 0, 1}^3, each contact once (grain 1 < grain 2, or a grain and its own image
    with s lexicographically positive). Needs the cutoff below the cell's smallest width."""
    centres, radii = np.asarray(centres_m, float), np.asarray(radii_m, float)
    n = len(radii)
    images = (centres[None, :, :] + (SHIFTS @ np.asarray(cell_m, float).T)[:, None, :]).reshape(-1, 3)
    cutoff = 2.0 * radii.max() + margin_m
    found = cKDTree(images).query_ball_point(centres, cutoff)
    first = np.repeat(np.arange(n), [len(f) for f in found])
    image = np.concatenate([np.asarray(f, dtype=np.intp) for f in found]) if n else np.zeros(0, np.intp)
    second, shift = image % n, SHIFTS[image // n]
    distance = np.linalg.norm(images[image] - centres[first], axis=1)
    touching = distance < radii[first] + radii[second] + margin_m
    positive = np.array([tuple(s) > (0, 0, 0) for s in shift], dtype=bool) if len(shift) else np.zeros(0, bool)
    once = (first < second) | ((first == second) & positive)
    keep = touching & once
    return np.stack([first[keep], second[keep]], axis=1), shift[keep]


def periodic_contacts_from_law(law: ContactLaw, packing: PeriodicPacking, tangential_ratio: float | None = None,
                               shear_forces_n: np.ndarray | None = None,
                               friction_coefficient: float | None = None) -> PeriodicContacts:
    """Contact arrays of a periodic packing: overlaps from the geometry, f and k_n = df/d(delta) from the law
    (zero for an open contact; with lateral extension the self-consistent forces and the tangent at delta + L);
    k_t = ``tangential_ratio`` * k_n if given; ``friction_coefficient`` mu for every contact."""
    pairs = np.asarray(packing.pairs, dtype=np.intp).reshape(-1, 2)
    shifts = np.asarray(packing.image_shifts, dtype=np.intp).reshape(-1, 3)
    radii = np.asarray(packing.radii_m, float)
    branch = packing.centres_m[pairs[:, 1]] + shifts @ packing.cell_m.T - packing.centres_m[pairs[:, 0]]
    overlap = radii[pairs[:, 0]] + radii[pairs[:, 1]] - np.linalg.norm(branch, axis=1)
    r1, r2 = radii[pairs[:, 0]], radii[pairs[:, 1]]
    closed = overlap > 0
    lateral = None
    force, stiffness = law_forces_and_stiffnesses(law, np.where(closed, overlap, 0.0), r1, r2)
    if law.lateral_extension:
        coupling = LateralCoupling(pairs[:, 0], pairs[:, 1], branch, radii, np.ones(len(radii), dtype=bool),
                                   law.young_pa, law.poisson, law.lateral_extension_source)
        for _ in range(SELF_CONSISTENT_ITERATIONS):
            offsets = coupling.offsets(force)
            law_overlap = np.where(closed, overlap + onset_offset(offsets, overlap, law.lateral_extension_onset), 0.0)
            updated, stiffness = law_forces_and_stiffnesses(law, law_overlap, r1, r2, force)
            change = np.max(np.abs(updated - force), initial=0.0) / max(float(np.mean(np.abs(updated))), 1e-300)
            force = updated
            if change <= SELF_CONSISTENT_CHANGE:
                break
        else:
            if change > 1e-13:
                raise RuntimeError(f"lateral-extension fixed point not reached (last change {change:.2g})")
        lateral, _ = law_lateral_extension(law.young_pa, law.poisson, law.lateral_extension_source,
                                           law.lateral_extension_onset, overlap, offsets)
    m = len(pairs)
    tangential = None if tangential_ratio is None else tangential_ratio * stiffness
    friction = None if friction_coefficient is None else np.full(m, float(friction_coefficient))
    return PeriodicContacts(np.asarray(packing.centres_m, float), radii, pairs, shifts,
                            np.asarray(packing.cell_m, float), force, stiffness, tangential, shear_forces_n, friction,
                            None, lateral)


def grain_forces(contacts: PeriodicContacts) -> np.ndarray:
    """(n, 3) net force on each grain [N]: F on grain 2, -F on grain 1 of every contact."""
    net = np.zeros((len(contacts.radii_m), 3))
    force = contacts.contact_forces_n()
    np.add.at(net, contacts.pairs[:, 1], force)
    np.add.at(net, contacts.pairs[:, 0], -force)
    return net


def equilibrate(law: ContactLaw, packing: PeriodicPacking, tolerance: float = 1e-10,
                max_iterations: int = 40) -> PeriodicPacking:
    """Grain centres in force balance in the held cell (Newton, grain 0's translations pinned): max |net force|
    <= ``tolerance`` * mean contact force. Every grain moves (remove rattlers first)."""
    centres = packing.centres_m.copy()
    for _ in range(max_iterations):
        state = replace(packing, centres_m=centres)
        contacts = periodic_contacts_from_law(law, state)
        net = grain_forces(contacts)
        scale = float(np.mean(contacts.forces_n[contacts.forces_n > 0]))
        if np.max(np.abs(net)) <= tolerance * scale:
            return state
        system = assemble(contacts.as_wall_contacts(), geometric=True,
                          mechanical=np.ones(len(packing.radii_m), dtype=bool))
        rhs = np.r_[net.ravel(), np.zeros(system.matrix.shape[0] - system.dofs)][3:]
        step = spla.spsolve(system.matrix[3:, 3:].tocsc(), rhs)[:system.dofs - 3]
        centres = centres + np.r_[np.zeros(3), step].reshape(-1, 3)
    raise RuntimeError(f"periodic equilibrium not reached in {max_iterations} Newton steps "
                       f"(max net force {np.max(np.abs(net)) / scale:.2g} of the mean contact force)")


def finite_difference_stiffness(law: ContactLaw, packing: PeriodicPacking, strain: float = 1e-6,
                                relax: bool = True) -> np.ndarray:
    """(6, 6) C_IJ = d sigma_I / d e_J [Pa] by central differences of (re-equilibrated, if ``relax``) cells."""
    modulus = np.zeros((6, 6))
    for b in range(6):
        stresses = []
        for sign in (1.0, -1.0):
            state = packing.strained(sign * strain * np.eye(6)[b])
            if relax:
                state = equilibrate(law, state)
            stresses.append(voigt_stress(love_weber_stress_pa(periodic_contacts_from_law(law, state))))
        modulus[:, b] = (stresses[0] - stresses[1]) / (2.0 * strain)
    return modulus


def fcc_cell(law: ContactLaw, cells: int, radius_m: float, overlap_ratio: float, radius_jitter: float = 0.0,
             seed: int = 0) -> PeriodicPacking:
    """cells^3 FCC conventional cells in a cubic periodic cell, nearest-neighbour distance
    d = 2R (1 - overlap_ratio / 2), radii R (1 + radius_jitter U(-1, 1)); equilibrated if jittered (the perfect
    lattice is balanced by symmetry)."""
    rng = np.random.default_rng(seed)
    distance = 2.0 * radius_m * (1.0 - overlap_ratio / 2.0)
    side = distance * SQRT2  # conventional cube a = sqrt2 d
    basis = np.array([[0, 0, 0], [0, 0.5, 0.5], [0.5, 0, 0.5], [0.5, 0.5, 0]])
    grid = np.array(list(product(range(cells), repeat=3)), dtype=float)
    centres = ((grid[:, None, :] + basis[None]).reshape(-1, 3)) * side
    radii = radius_m * (1.0 + radius_jitter * rng.uniform(-1.0, 1.0, len(centres)))
    cell = np.eye(3) * side * cells
    pairs, shifts = image_contacts(centres, radii, cell, margin_m=radius_jitter * 2 * radius_m + 1e-9 * radius_m)
    packing = PeriodicPacking(centres, radii, cell, pairs, shifts)
    return equilibrate(law, packing) if radius_jitter > 0 else packing


def simple_cubic_cell(law: ContactLaw, force_n: float, radius_m: float, cells: int) -> PeriodicPacking:
    """cells^3 SC lattice in a cubic periodic cell, every contact at force F (spacing 2R - delta_gg(F)); cells = 1
    is one grain touching its own six images. Pair law only."""
    if law.lateral_extension:
        raise ValueError("simple_cubic_cell is written for pair laws")
    spacing = 2.0 * radius_m - float(law.overlap_from_force(force_n, radius_m, radius_m))
    centres = np.array(list(product(range(cells), repeat=3)), dtype=float) * spacing
    radii = np.full(len(centres), radius_m)
    cell = np.eye(3) * spacing * cells
    pairs, shifts = image_contacts(centres, radii, cell, margin_m=1e-9 * radius_m)
    return PeriodicPacking(centres, radii, cell, pairs, shifts)


def _hertz_energy_and_forces(centres, radii, side, law):
    """Hertz energy U = sum (2/5) c delta^(5/2) [J] and net forces (-dU/dx) [N] in a cubic periodic cell."""
    wrapped = np.mod(centres, side)
    pairs = cKDTree(wrapped, boxsize=side).query_pairs(2.0 * radii.max(), output_type="ndarray")
    branch = wrapped[pairs[:, 1]] - wrapped[pairs[:, 0]]
    branch -= side * np.round(branch / side)
    length = np.linalg.norm(branch, axis=1)
    overlap = radii[pairs[:, 0]] + radii[pairs[:, 1]] - length
    touching = overlap > 0
    pairs, branch, length, overlap = pairs[touching], branch[touching], length[touching], overlap[touching]
    c = hertz.force_coefficient(radii[pairs[:, 0]], law.young_pa, law.poisson, radii[pairs[:, 1]])
    vector = (c * overlap ** 1.5 / length)[:, None] * branch
    net = np.zeros_like(centres)
    np.add.at(net, pairs[:, 1], vector)
    np.add.at(net, pairs[:, 0], -vector)
    return 0.4 * np.sum(c * overlap ** 2.5), net


def random_periodic_packing(law: ContactLaw, grains: int, radius_m: float, solid_fraction: float,
                            polydispersity: float = 0.2, seed: int = 0,
                            max_iterations: int = 20000) -> PeriodicPacking:
    """A disordered frictionless packing in a cubic periodic cell at a fixed solid fraction (above jamming):
    radii R (1 + polydispersity U(-1, 1)), uniform random centres, L-BFGS on the Hertz energy (the law's E, nu),
    rattlers removed (fewer than 4 force-carrying contacts, repeatedly), then :func:`equilibrate` with the law
    on the contact list (pairs within 1e-3 R of touching included); repeated while Newton leaves new rattlers."""
    rng = np.random.default_rng(seed)
    radii = radius_m * (1.0 + polydispersity * rng.uniform(-1.0, 1.0, grains))
    side = (4.0 / 3.0 * np.pi * np.sum(radii ** 3) / solid_fraction) ** (1.0 / 3.0)
    centres = rng.uniform(0.0, side, (grains, 3))
    scale = float(hertz.force_coefficient(radius_m, law.young_pa, law.poisson, radius_m)) * radius_m ** 2.5

    def objective(flat):  # positions in units of R, energy in units of c R^(5/2)
        energy, net = _hertz_energy_and_forces(flat.reshape(-1, 3) * radius_m, radii, side, law)
        return energy / scale, -net.ravel() * radius_m / scale

    quench = minimize(objective, centres.ravel() / radius_m, jac=True, method="L-BFGS-B",
                      options={"maxiter": max_iterations, "gtol": 1e-13, "ftol": 1e-15, "maxcor": 30})
    centres = np.mod(quench.x.reshape(-1, 3) * radius_m, side)
    cell = np.eye(3) * side
    for _ in range(10):
        pairs, shifts = image_contacts(centres, radii, cell, margin_m=1e-3 * radius_m)
        state = PeriodicPacking(centres, radii, cell, pairs, shifts)
        loaded = periodic_contacts_from_law(law, state).forces_n > 0
        mechanical = fabric.mechanical_grains(len(radii), pairs[loaded], np.zeros(0, dtype=np.intp))
        if mechanical.all():
            state = equilibrate(law, state)
            loaded = periodic_contacts_from_law(law, state).forces_n > 0
            if fabric.mechanical_grains(len(radii), pairs[loaded], np.zeros(0, dtype=np.intp)).all():
                return state
            centres = state.centres_m
            continue
        centres, radii = centres[mechanical], radii[mechanical]
        state = PeriodicPacking(centres, radii, cell, *image_contacts(centres, radii, cell, 1e-3 * radius_m))
        centres = equilibrate(law, state).centres_m
    raise RuntimeError("rattler removal did not settle in 10 rounds")
