"""The pure half of the YADE adapter: :class:`analysis.stiffness_matrix.PackingContacts` from the arrays of a
``yade_scripts.recording.ContactSnapshot`` (duck-typed, so this module never imports YADE).

Field conventions of the snapshot (:func:`yade_scripts.recording.contact_snapshot`): ``grain_pairs`` (m, 2)
grain indices, ``branch`` = centre 2 - centre 1, ``grain_normal_vectors`` and ``grain_shear_vectors`` the
normal and shear force on grain 2 [N], ``grain_forces`` |normal force|; ``wall_grains``, ``wall_forces``,
``wall_arms`` (grain centre -> wall face, length R - delta), ``wall_overlaps`` [m]. Mapping:

    l = |branch|, n = branch / l, f = grain_forces (n . F_n >= 0 checked: compression), T = shear vector,
    k_n = law.normal_stiffness(R1 + R2 - l, R1, R2),  k_w = law.normal_stiffness(delta_w, R),
    wall index = 2 a + (arm_a > 0) with a = argmax |arm| (the arm points from the centre to the wall).

The tangent k_n is evaluated at the law overlap: the geometric one for a pair law; with lateral extension
delta + L(F), L the offsets of the snapshot's own forces (bodies: grains 0..n-1, walls n + index; normals: the
branch and the walls' axes; E, nu and U's source from the law), as the law adapter imposes the coupled law;
the kernel then couples the contacts (:mod:`analysis.stiffness_lateral`). ``law_force_mismatch`` reports
max |f_law(law overlap) - f| / mean f over loaded contacts: ~1e-12 when the law adapter has imposed the
law everywhere, 3e-4 to 6e-3 in the smoke packings run to a law residual of 1e-4 (weak contacts formed between two law
updates carry YADE's own force). Friction: ``friction_coefficient`` mu = tan(phi) (scalar or per contact) lets
the kernel find the contacts at the Coulomb limit; YADE's Mindlin law with ``includeAdhesion`` (the law adapter's
two-constant form) slides at mu (f + adhesionForce), so pass ``adhesion_forces_n`` then.

Opening contacts: YADE's forces are those of the step's start, the positions of its end, so a contact that YADE
still loads can have a geometric overlap <= 0 in the snapshot (it opened during the step). It has no law tangent
(k = 0) and the coupled kernel cannot take it (a loaded contact needs k > 0: the level lost its moduli at 1 MPa in
an N = 300 packing at nu = 0.49); it is unloaded instead (f = 0), its force counted in ``law_force_mismatch``.
With lateral_extension_onset = "phased" its law force tends to 0 as the overlap does, so little is dropped.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from analysis.contact.lateral_extension import LateralCoupling
from analysis.contact.law import ContactLaw
from analysis.stiffness_lateral import law_lateral_extension
from analysis.stiffness_matrix import WALL_NORMALS, PackingContacts


def wall_index_from_arms(arms_m: np.ndarray) -> np.ndarray:
    """(w,) wall index 0..5 (-x, +x, -y, +y, -z, +z) of wall contacts from their arms centre -> wall face."""
    arms = np.asarray(arms_m, dtype=float).reshape(-1, 3)
    axis = np.argmax(np.abs(arms), axis=1)
    return 2 * axis + (arms[np.arange(len(arms)), axis] > 0)


def pair_geometry(snapshot: Any, radii_m: np.ndarray) -> tuple[np.ndarray, ...]:
    """(pairs, branch, length, normals, forces, R1, R2, geometric overlap, tensile) of a snapshot's grain pairs [m, N].

    ``tensile`` marks pairs whose normal force points from grain 2 to grain 1: none for a compressive law, but the
    law adapter's two-constant contact form (Fn = kno u^1.5 - adhesionForce) leaves a contact whose overlap shrank
    since the last law update slightly attractive (at most a third of its force there). Their ``forces`` are 0 here;
    :func:`law_forces_for_tensile` gives them the law's force at their overlap, the one the law would impose."""
    pairs = np.asarray(snapshot.grain_pairs, dtype=np.intp).reshape(-1, 2)
    branch = np.asarray(snapshot.branch, dtype=float).reshape(-1, 3)
    length = np.linalg.norm(branch, axis=1)
    normals = branch / length[:, None]
    forces = np.asarray(snapshot.grain_forces, dtype=float)
    along = np.sum(np.asarray(snapshot.grain_normal_vectors, dtype=float).reshape(-1, 3) * normals, axis=1)
    tensile = along < -1e-9 * max(float(forces.max(initial=0.0)), 1e-300)
    forces = np.where(tensile, 0.0, forces)
    r1, r2 = radii_m[pairs[:, 0]], radii_m[pairs[:, 1]]
    return pairs, branch, length, normals, forces, r1, r2, np.clip(r1 + r2 - length, 0.0, None), tensile


def law_forces_for_tensile(law: ContactLaw, forces_n: np.ndarray, tensile: np.ndarray, law_overlap_m: np.ndarray,
                           radius_m: np.ndarray, partner_radius_m: np.ndarray) -> np.ndarray:
    """``forces_n`` with the tensile pairs' replaced by the law's force at their law overlap [N] (zero where they do
    not overlap): a compressive law carries no tension, and these pairs are off it only between two updates."""
    if not np.any(tensile):
        return forces_n
    forces = forces_n.copy()
    closed = tensile & (law_overlap_m > 0)
    forces[closed] = law.normal_force(law_overlap_m[closed], radius_m[closed], partner_radius_m[closed])
    return forces


def coulomb_limits(friction_coefficient: float | np.ndarray | None, adhesion_forces_n: np.ndarray | None,
                   forces_n: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """(mu per contact, Coulomb limit mu (f + adhesionForce) [N]) as YADE's Mindlin law with includeAdhesion slides,
    or None where not given."""
    if friction_coefficient is None:
        return None, None
    friction = np.broadcast_to(np.asarray(friction_coefficient, dtype=float), (len(forces_n),)).copy()
    if adhesion_forces_n is None:
        return friction, None
    return friction, friction * (forces_n + np.asarray(adhesion_forces_n, dtype=float))


def contacts_from_snapshot(snapshot: Any, centres_m: np.ndarray, radii_m: np.ndarray, box_sides_m: np.ndarray,
                           law: ContactLaw, tangential_stiffness_n_per_m: np.ndarray | None = None,
                           with_shear_forces: bool = True, friction_coefficient: float | np.ndarray | None = None,
                           adhesion_forces_n: np.ndarray | None = None) -> tuple[PackingContacts, float]:
    """(PackingContacts, law_force_mismatch) of one snapshot. ``tangential_stiffness_n_per_m`` (m,), e.g.
    YADE's MindlinPhys.ks per contact, makes it frictional (rotations become DOFs); the snapshot's shear
    forces then enter the geometric terms unless ``with_shear_forces`` is False. ``friction_coefficient``
    (scalar or (m,)) and ``adhesion_forces_n`` ((m,) Mindlin's adhesionForce) set the Coulomb limits,
    mu (f + adhesion), that ``tangent_moduli(..., sliding=...)`` needs."""
    radii = np.asarray(radii_m, dtype=float)
    pairs, branch, length, normals, forces, r1, r2, overlap, tensile = pair_geometry(snapshot, radii)
    wall_grains = np.asarray(snapshot.wall_grains, dtype=np.intp)
    wall_index = wall_index_from_arms(snapshot.wall_arms)
    wall_overlap = np.clip(np.asarray(snapshot.wall_overlaps, dtype=float), 0.0, None)
    wall_forces = np.asarray(snapshot.wall_forces, dtype=float)
    lateral = None
    law_overlap, wall_law_overlap = overlap, wall_overlap
    if law.lateral_extension:
        n = len(radii)
        coupling = LateralCoupling(np.r_[pairs[:, 0], wall_grains], np.r_[pairs[:, 1], n + wall_index],
                                   np.vstack([normals, WALL_NORMALS[wall_index]]), np.r_[radii, np.ones(6)],
                                   np.r_[np.ones(n, dtype=bool), np.zeros(6, dtype=bool)], law.young_pa, law.poisson,
                                   law.lateral_extension_source)
        lateral, overlaps = law_lateral_extension(law.young_pa, law.poisson, law.lateral_extension_source,
                                                  law.lateral_extension_onset, np.r_[overlap, wall_overlap],
                                                  coupling.offsets(np.r_[forces, wall_forces]))
        law_overlap, wall_law_overlap = overlaps[:len(pairs)], overlaps[len(pairs):]
    forces = law_forces_for_tensile(law, forces, tensile, law_overlap, r1, r2)
    stiffness = np.zeros(len(pairs))
    closed = law_overlap > 0
    stiffness[closed] = law.normal_stiffness(law_overlap[closed], r1[closed], r2[closed])
    wall_stiffness = np.zeros(len(wall_grains))
    touching = wall_law_overlap > 0
    wall_stiffness[touching] = law.normal_stiffness(wall_law_overlap[touching], radii[wall_grains[touching]])
    loaded, wall_loaded = forces > 0, wall_forces > 0
    mean_force = float(np.mean(np.r_[forces[loaded], wall_forces[wall_loaded]])) if (loaded.any() or
                                                                                     wall_loaded.any()) else 1.0
    mismatch = np.abs(law.normal_force(law_overlap[loaded], r1[loaded], r2[loaded]) - forces[loaded]) / mean_force
    wall_mismatch = np.abs(law.normal_force(wall_law_overlap[wall_loaded], radii[wall_grains[wall_loaded]])
                           - wall_forces[wall_loaded]) / mean_force
    forces, wall_forces = np.where(closed, forces, 0.0), np.where(touching, wall_forces, 0.0)  # opening contacts: module docstring
    shear = None
    if tangential_stiffness_n_per_m is not None and with_shear_forces:
        shear = np.asarray(snapshot.grain_shear_vectors, dtype=float).reshape(-1, 3)
    friction, limits = coulomb_limits(friction_coefficient, adhesion_forces_n, forces)
    contacts = PackingContacts(np.asarray(centres_m, dtype=float), radii, pairs, normals, forces, stiffness, length,
                               wall_grains, wall_index, wall_forces, wall_stiffness,
                               np.asarray(box_sides_m, dtype=float), tangential_stiffness_n_per_m, shear, friction,
                               limits, lateral)
    return contacts, float(np.max(np.r_[mismatch, wall_mismatch], initial=0.0))
