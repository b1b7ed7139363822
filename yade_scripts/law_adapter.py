"""Impose the case's contact law inside YADE's Hertz-Mindlin stepping.

``Law2_ScGeom_MindlinPhys_Mindlin`` computes Fn = kno * un^(3/2) from the total overlap un
and reads ``kno`` per interaction. Setting kno = F_law(un) / un^(3/2) on an interaction
makes it carry the force of any law of :mod:`analysis.contact` at that overlap. Two uses:

* walls: ``Ip2_FrictMat_FrictMat_MindlinPhys`` treats a Box contact as sphere-sphere with
  R* = R/2 (0.7071 x Hertz), and every new contact gets that default again, so every
  wall contact is re-imposed at every update and checked by the law residual;
* custom laws (Tatara, roughness, lateral extension): every contact is re-imposed. In assemblies they use
  Mindlin's ``includeAdhesion`` as a second constant, Fn = kno un^(3/2) - adhesionForce, so that both the
  force and the tangent match the law at each update (:meth:`LawAdapter.force_offset`). With lateral
  extension a case can ask for the coupled tangent under proportional loading instead of the pair law's
  (``numerics.lateral_extension_tangent``, :func:`analysis.contact.lateral_extension.proportional_loading_tangent`):
  the offsets then grow with the forces between updates as well.

Light contacts of lateral-extension laws: a contact whose offset L is comparable to its geometric overlap u (a light
grain pressed mostly by its neighbours' bulges) has a two-constant form with ~(1 + L/u) times the curvature of the
law f(u + L), so between updates it falls far behind the law and each update puts it back at a fixed overlap. In a
random packing at damping 0.2 that work feeds a steady vibration that stalls the levels above ~30 MPa. So after each
update the contacts with L > ``light_contact_ratio`` u are remembered (grain pairs and wall contacts), and a per-step
hook (:meth:`LawAdapter.reimpose_light_contacts`) re-imposes f(u + L) on them, L from the current forces of their
grains' other contacts (the normals held at the update's) (benchmarks/results/packing_performance_notes.md).

Onset: the law overlap is u + onset_offset(L, u) (``law.lateral_extension_onset``; with "phased" min(L, u), so a contact
closing inside a neighbour's bulge carries f(2u) and tangent 2 f'(2u) instead of jumping to f(L) at first touch,
:func:`analysis.contact.lateral_extension.onset_offset`); :meth:`LawAdapter.overlap_gain` is that factor 2.

The law residual max |F_yade - F_law(un)| / mean F_law is part of every equilibrium test, so no
contact can carry a stale or default stiffness at a recorded state.

Tangential stiffness: with a custom law every grain pair's Mindlin ``kso`` is re-imposed at each update too, so that
YADE's ks = kso sqrt(un) is the law's k_t = [2(1 - nu)/(2 - nu)] dF/d(delta) at the law overlap
(:mod:`analysis.contact.tangential`; for stock Hertz that is YADE's own kso, which is left alone). The update also
writes ``ks`` itself (YADE recomputes the same value at the next step), so a state recorded right after an update
carries k_t. Walls are frictionless: their ks carries no force and keeps Ip2's value. The tangential residual
max |ks_yade - k_t| / mean k_t over the grain pairs of frictional grains (whose ks carry force) is folded into
the law residual that :meth:`LawAdapter.update` returns and into :attr:`LawAdapter.stress_weighted_residual`
(the larger of the force and the stiffness one), so the equilibrium tests hold k_t to account as well; each
part is kept apart for reporting (``force_*``, ``tangential_*`` attributes).

The stress servo (TriaxialStressController) steps each wall by (F - F_goal)/k with k the sum of
the wall contacts' ``kn``, which Mindlin sets to 1.5 kno sqrt(un), Hertz's tangent. For a law whose
tangent differs much from that (the light-load regime of a rough surface is nearly exponential),
the servo overshoots into a limit cycle. So for custom laws in lattices and the single grain a
``PyRunner`` placed between the InteractionLoop and the servo calls
:meth:`LawAdapter.impose_wall_tangent_stiffness` every step: it rescales each wall contact's ``kn`` to the
law's own tangent dF/d(un) (with the two-constant form the ratio is 1 wherever the law's force exponent is
at most 2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from yade import O

from analysis.contact.lateral_extension import (LateralCoupling, fixed_point_error_bound, onset_offset,
                                                onset_overlap_gain, onset_phased, proportional_loading_tangent)
from analysis.contact.law import ContactLaw, expanded_force_and_stiffness
from analysis.contact.tangential import mindlin_shear_coefficient, tangential_stiffness


@dataclass
class ContactArrays:
    """Snapshot of the real interactions that the law governs."""

    phys: list  # their IPhys (MindlinPhys): what an update writes kno and adhesionForce to
    overlap_m: np.ndarray
    radius_m: np.ndarray
    partner_radius_m: np.ndarray
    yade_force_n: np.ndarray
    body1: np.ndarray  # the grain (the law's R)
    body2: np.ndarray  # the other grain or the wall
    coupling: LateralCoupling | None = None  # lateral extension only: the offsets' geometry at this snapshot
    law_constants: dict = field(default_factory=dict)  # ContactLaw.pair_constants of these contacts
    yade_shear_stiffness_n_per_m: np.ndarray | None = None  # MindlinPhys.ks (custom laws only)
    frictional_grains: bool = False  # the grains' material has friction: grain pairs' ks carry force (custom laws)
    interactions: list = field(default_factory=list)  # the Interaction objects of ``phys`` (the light-contact hook's)

    @property
    def grain_pair(self) -> np.ndarray:
        """Contacts between two grains (a wall's partner radius is inf)."""
        return np.isfinite(self.partner_radius_m)


@dataclass
class LightContacts:
    """The contacts the per-step hook re-imposes between updates (:meth:`LawAdapter.reimpose_light_contacts`), with
    the pair law expanded to second order about each one's law overlap at the update
    (:func:`analysis.contact.law.expanded_force_and_stiffness`)."""

    interactions: list  # their Interaction objects (one that YADE erased since is skipped: not isReal)
    offsets_m: np.ndarray  # lateral-extension offset L of each (before the onset), refreshed every step
    law_overlap_m: np.ndarray  # delta_0 = u + L at the update
    force_n: np.ndarray  # f(delta_0)
    stiffness_n_per_m: np.ndarray  # f'(delta_0)
    curvature_n_per_m2: np.ndarray  # f''(delta_0)
    friction_coefficient: float | None  # tan(phi) of frictional grains (the Coulomb limit follows the offset)
    coupling: LateralCoupling  # the update's, restricted to the support: the light offsets from its forces
    light_index: np.ndarray  # the light contacts' places in the support
    offset_matrix: object | None  # LateralCoupling.offset_matrix of those places (linear U), else None
    support_interactions: list  # the contacts sharing a grain with a light one (their L's inputs), light ones too


# Largest attractive offset a / F (see force_offset): 1/3 matches the tangent of laws up to force exponent 2
# (rough_power's light-load branch); a contact then turns attractive only if its overlap falls below 0.4 of
# the updated one before the next update, and at most by F/3.
ATTRACTIVE_OFFSET_RATIO = 1.0 / 3.0
SELF_CONSISTENT_ITERATIONS = 8  # at most, per update, of the lateral-extension coupling
SELF_CONSISTENT_CHANGE = 1e-12  # relative force change that ends them (LawAdapter.self_consistent_change)


def mindlin_offset(force_n: np.ndarray, tangent_n_per_m: np.ndarray, overlap_m: np.ndarray) -> np.ndarray:
    """Mindlin ``adhesionForce`` a [N] of the two-constant form kno u^1.5 - a with the law's force F and slope k at
    the overlap u: a = min(ATTRACTIVE_OFFSET_RATIO F, k u / 1.5 - F) (why: :meth:`LawAdapter.force_offset`)."""
    return np.minimum(ATTRACTIVE_OFFSET_RATIO * force_n, tangent_n_per_m * overlap_m / 1.5 - force_n)


def mindlin_kno(force_n: np.ndarray, offset_n: np.ndarray, overlap_m: np.ndarray) -> np.ndarray:
    """Mindlin ``kno`` [N/m^1.5] that carries the force F at the overlap u > 0 with the offset a: (F + a) / u^1.5."""
    return (force_n + offset_n) / overlap_m ** 1.5


def coulomb_limit_ratio(friction_coefficient: float, force_n: np.ndarray, offset_n: np.ndarray) -> np.ndarray:
    """``tangensOfFrictionAngle`` tan(phi) F / (F + a), so that Mindlin's limit tan(phi_pair) (Fn + a) is the law's
    tan(phi) F (why: :meth:`LawAdapter.impose_coulomb_limit`)."""
    return friction_coefficient * force_n / (force_n + offset_n)


class LawAdapter:
    """Keeps every governed interaction's ``kno`` consistent with ``law``."""

    def __init__(self, law: ContactLaw, wall_ids: list[int], radius_by_body: np.ndarray,
                 deformable_by_body: np.ndarray, force_offsets: bool = False, tangent_servo: bool = True,
                 self_consistent_change: float = SELF_CONSISTENT_CHANGE, proportional_loading_tangent: bool = False,
                 light_contact_ratio: float = 0.0):
        """``wall_ids`` in the servo's order (left, right, bottom, top, back, front): wall i faces axis i // 2.

        ``force_offsets``: the two-constant contact form (see :meth:`update`); ``tangent_servo``: the scene has
        the per-step hook that gives the servo the law's wall tangents (only non-Hertz laws use it);
        ``self_consistent_change``: where the lateral-extension fixed point stops (:meth:`self_consistent_forces`);
        ``proportional_loading_tangent``: the coupled tangent between updates
        (``numerics.lateral_extension_tangent = "proportional_loading"``); ``light_contact_ratio``: contacts with a
        lateral-extension offset above this fraction of their overlap get the law every step (module docstring;
        0: never, ``numerics.light_contact_ratio``).
        """
        self.law = law
        # With Law2...Mindlin.includeAdhesion, Fn = kno un^1.5 - adhesionForce: two constants per contact
        # (see update) so that both the force and the tangent match the law at the update.
        self.force_offsets = force_offsets
        self.wall_ids = set(wall_ids)
        self.is_wall = np.zeros(len(radius_by_body), dtype=bool)
        self.is_wall[list(wall_ids)] = True
        self.wall_normals = np.zeros((len(radius_by_body), 3))
        for index, wall in enumerate(wall_ids):
            self.wall_normals[wall, index // 2] = 1.0
        self.radius_by_body = radius_by_body
        self.deformable_by_body = deformable_by_body
        # Stock Hertz is exact between grains: only wall contacts need imposing then.
        self.governs_all_contacts = not law.is_stock_hertz
        # Non-Hertz laws give the servo their own tangent stiffness where the scene has the hook (module docstring).
        self.needs_tangent_servo = tangent_servo and not law.is_stock_hertz
        self._wall_tangent_ratios: list[tuple[object, float]] = []
        self.stress_weighted_residual = 0.0  # of the last update: max of the two below
        self.force_residual = 0.0  # max |F_yade - F_law| / mean F_law of the last update (law_residual)
        self.force_weighted_residual = 0.0  # weighted_law_residual of the forces
        self.tangential_residual = 0.0  # max |ks_yade - k_t| / mean k_t over frictional grain pairs (custom laws)
        self.tangential_weighted_residual = 0.0  # sum |ks_yade - k_t| / sum k_t over the same contacts
        # Custom laws impose k_t on every grain pair; stock Hertz keeps YADE's own kso (it is Mindlin's k_t).
        self.governs_tangential = not law.is_stock_hertz
        self.self_consistent_change = self_consistent_change
        self.proportional_loading_tangent = proportional_loading_tangent
        self.light_contact_ratio = light_contact_ratio
        self.light_contacts: LightContacts | None = None  # of the last update (remember_light_contacts)

    def governed_interactions(self) -> list:
        """The real interactions the law governs, fetched without a Python pass over virtual ones: for
        stock Hertz only the walls' contacts (``withBody``), else every real interaction."""
        if self.governs_all_contacts:
            return O.interactions.all(True)
        return [interaction for wall in self.wall_ids for interaction in O.interactions.withBody(wall)]

    def gather(self) -> ContactArrays:
        """One Python pass over the governed interactions (ids, overlap, force, IPhys); the rest is vectorised.

        The lateral-extension offsets also need each contact's normal: ScGeom's is the unit vector between
        the sphere centres (a wall's: its axis), so it comes from the bodies' positions, one pass over the
        bodies instead of a Vector3 read per interaction (which cost as much as the rest of the pass)."""
        interactions = self.governed_interactions()
        rows = [(interaction.id1, interaction.id2, float(interaction.geom.penetrationDepth), interaction.phys)
                for interaction in interactions]
        phys = [row[3] for row in rows]
        ids = np.array([row[:2] for row in rows], dtype=np.intp).reshape(-1, 2)
        overlap = np.array([row[2] for row in rows], dtype=float)
        shear_stiffness, frictional = None, False
        if self.governs_tangential:
            values = np.array([(float(physics.normalForce.norm()), float(physics.ks)) for physics in phys],
                              dtype=float).reshape(-1, 2)
            force, shear_stiffness = values[:, 0], values[:, 1]
            frictional = self.grains_are_frictional(ids)
        else:
            force = np.array([float(physics.normalForce.norm()) for physics in phys], dtype=float)
        swap = self.is_wall[ids[:, 0]]  # keep the grain first: its radius is the law's R
        body1 = np.where(swap, ids[:, 1], ids[:, 0])
        body2 = np.where(swap, ids[:, 0], ids[:, 1])
        radius = self.radius_by_body[body1]
        partner = np.where(self.is_wall[body2], np.inf, self.radius_by_body[body2])
        contacts = ContactArrays(phys, overlap, radius, partner, force, body1, body2,
                                 yade_shear_stiffness_n_per_m=shear_stiffness, frictional_grains=frictional,
                                 interactions=interactions)
        if self.force_offsets and phys:  # the law is then evaluated several times for these contacts
            contacts.law_constants = self.law.pair_constants(radius, partner)
        if self.law.lateral_extension and phys:
            shifts = None
            if O.periodic:  # a Python pass over the interactions for their image shifts (no walls: no swap)
                shifts = np.array([tuple(interaction.cellDist) for interaction in interactions],
                                  dtype=float).reshape(-1, 3)
            contacts.coupling = LateralCoupling(body1, body2, self.contact_normals(body1, body2, shifts),
                                                self.radius_by_body, self.deformable_by_body, self.law.young_pa,
                                                self.law.poisson, source=self.law.lateral_extension_source)
        return contacts

    def grains_are_frictional(self, ids: np.ndarray) -> bool:
        """Whether the grains' material has a friction angle (one read: scene.set_friction gives the material and
        every grain pair the same angle, and Ip2 gives new pairs the material's)."""
        grains = ids[~self.is_wall[ids]]
        return bool(grains.size) and float(O.bodies[int(grains[0])].material.frictionAngle) > 0

    def contact_normals(self, body1: np.ndarray, body2: np.ndarray, image_shifts: np.ndarray | None = None
                        ) -> np.ndarray:
        """Contact normals (m, 3), any sign: centre to centre between grains, the wall's axis at a wall. In a periodic
        cell body 2 is the image shifted by ``image_shifts`` (m, 3) cells (``interaction.cellDist``): the branch is
        x2 + H s - x1, H the cell matrix ``O.cell.hSize`` (without the shift a contact across the cell boundary would
        point across the whole cell)."""
        positions = np.array([(float(pos[0]), float(pos[1]), float(pos[2]))
                              for pos in (body.state.pos for body in O.bodies)])
        wall = self.is_wall[body2]
        between = positions[body2] - positions[body1]
        if image_shifts is not None:
            cell = np.array([[float(O.cell.hSize[i][j]) for j in range(3)] for i in range(3)])
            between = between + np.asarray(image_shifts, dtype=float) @ cell.T
        return np.where(wall[:, None], self.wall_normals[body2], between)

    def law_overlaps(self, contacts: ContactArrays, forces_n: np.ndarray | None = None) -> np.ndarray:
        """Overlap [m] at which the pair law is evaluated: geometric, plus the lateral-extension offsets that
        the contact forces ``forces_n`` (default: YADE's current ones) give."""
        if contacts.coupling is None:
            return contacts.overlap_m
        offsets = contacts.coupling.offsets(contacts.yade_force_n if forces_n is None else forces_n)
        return contacts.overlap_m + onset_offset(offsets, contacts.overlap_m, self.law.lateral_extension_onset)

    def overlap_gain(self, overlap_m: np.ndarray, law_overlap_m: np.ndarray) -> np.ndarray:
        """d(law overlap)/d(geometric overlap) at fixed offsets: 2 where the phased onset holds the law overlap at 2u
        (:func:`analysis.contact.lateral_extension.onset_offset`), else 1; the contact's tangent dF/du is this times
        the pair law's."""
        return onset_overlap_gain(onset_phased(law_overlap_m - overlap_m, overlap_m, self.law.lateral_extension_onset))

    def self_consistent_forces(self, contacts: ContactArrays, law_overlap: np.ndarray, target: np.ndarray,
                               tangent: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Fixed point F = F_law(u + offsets(F)) at the current geometry (lateral extension only); returns the
        law overlaps, forces and (if asked for) tangents at it.

        The offsets of a contact depend on the forces at the grains' other contacts; imposing forces computed
        from YADE's previous ones would leave the coupling one iteration behind at every update. The iterations
        stop once the forces are within ``self_consistent_change`` (relative) of the fixed point
        (:func:`fixed_point_error_bound`): its default is for the single grain and the lattices, whose law
        tolerances go down to 1e-10; random packings stop at scene.RANDOM_SELF_CONSISTENT_CHANGE. Each iteration
        starts Tatara's root solve from the previous forces; the fixed point contracts fast (a few iterations).
        """
        if not self.law.lateral_extension:
            return law_overlap, target, tangent
        previous_change = None
        for _ in range(SELF_CONSISTENT_ITERATIONS):
            law_overlap = self.law_overlaps(contacts, target)
            updated, tangent = self.evaluate(contacts, law_overlap, tangent is not None, force_guess_n=target)
            change = np.max(np.abs(updated - target)) / max(float(np.mean(np.abs(target))), 1e-300)
            target = updated
            if fixed_point_error_bound(change, previous_change) < self.self_consistent_change:
                break
            previous_change = change
        return law_overlap, target, tangent

    def evaluate(self, contacts: ContactArrays, law_overlap: np.ndarray, with_tangent: bool,
                 force_guess_n: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
        """:meth:`contact_forces` and, if asked, the law's tangents [N/m] from one evaluation of the law; a root
        solve (Tatara) starts from ``force_guess_n`` [N] (default: YADE's current forces, which an update left
        on the law: one or two Newton steps instead of four)."""
        guess = contacts.yade_force_n if force_guess_n is None else force_guess_n
        if not with_tangent:
            return self.contact_forces(contacts, law_overlap, guess), None
        force, tangent = self.law.normal_force_and_stiffness(law_overlap, contacts.radius_m, contacts.partner_radius_m,
                                                             force_guess_n=guess, constants=contacts.law_constants)
        geometric = contacts.overlap_m > 0
        return np.where(geometric, force, 0.0), np.where(geometric, tangent, 0.0)

    def contact_forces(self, contacts: ContactArrays, law_overlap: np.ndarray,
                       force_guess_n: np.ndarray | None = None) -> np.ndarray:
        """Law force [N] at ``law_overlap``, zero where the spheres do not overlap geometrically.

        The lateral-extension offset corrects the overlap of an existing contact; a pair whose gap is smaller
        than the offset (a bulge reaching a neighbour) is no contact in YADE and can carry no force, so it
        must not count in the law residual either."""
        force = self.law.normal_force(law_overlap, contacts.radius_m, contacts.partner_radius_m, force_guess_n)
        return np.where(contacts.overlap_m > 0, force, 0.0)

    def update(self) -> float:
        """Re-impose the law on every governed contact; returns the law residual before the update: the larger
        of the force residual and (custom laws) the tangential-stiffness one (module docstring)."""
        contacts = self.gather()
        if not contacts.phys:
            self._wall_tangent_ratios = []
            self.stress_weighted_residual = self.force_residual = self.force_weighted_residual = 0.0
            self.tangential_residual = self.tangential_weighted_residual = 0.0
            return 0.0
        law_overlap = self.law_overlaps(contacts)
        governs_pairs = self.governs_tangential and bool(np.any(contacts.grain_pair))
        target, tangent = self.evaluate(contacts, law_overlap, self.force_offsets or governs_pairs)
        self.force_residual = law_residual(contacts.yade_force_n, target)
        self.force_weighted_residual = weighted_law_residual(contacts.yade_force_n, target)
        if governs_pairs:
            self.tangential_residual, self.tangential_weighted_residual = self.tangential_residuals(contacts, tangent)
        residual = max(self.force_residual, self.tangential_residual)
        self.stress_weighted_residual = max(self.force_weighted_residual, self.tangential_weighted_residual)
        law_overlap, target, tangent = self.self_consistent_forces(contacts, law_overlap, target, tangent)
        positive = contacts.overlap_m > 0
        if governs_pairs:  # the pair law's tangent at the law overlap, before any coupled tangent below
            self.impose_tangential_stiffness(contacts, tangent, positive)
        # kno only scales un^(3/2); at un <= 0 any finite value is harmless, keep the old one.
        kno = np.zeros_like(target)
        if self.force_offsets:
            gain = self.overlap_gain(contacts.overlap_m, law_overlap)
            if contacts.coupling is not None and self.proportional_loading_tangent:  # the offsets follow the forces
                # a phased contact's law overlap (2u) does not follow its neighbours' forces: no gain from them
                tangent = proportional_loading_tangent(tangent, target,
                                                       np.where(gain > 1.0, 0.0, law_overlap - contacts.overlap_m))
            tangent = gain * tangent
            offset = self.force_offset(contacts, tangent, target, positive)
            kno[positive] = mindlin_kno(target[positive], offset[positive], contacts.overlap_m[positive])
            for physics, value, extra, is_positive in zip(contacts.phys, kno.tolist(), offset.tolist(),
                                                          positive.tolist()):
                if is_positive:
                    physics.kno = value
                    physics.adhesionForce = extra
            if contacts.frictional_grains:
                self.impose_coulomb_limit(contacts, target, offset, positive)
            self.remember_light_contacts(contacts, law_overlap, target, positive)
        else:
            kno[positive] = target[positive] / contacts.overlap_m[positive] ** 1.5
            for physics, value, is_positive in zip(contacts.phys, kno.tolist(), positive.tolist()):
                if is_positive:
                    physics.kno = value
        if self.needs_tangent_servo:
            self._remember_wall_tangents(contacts, law_overlap, kno, positive)
        return residual

    def tangential_targets(self, normal_tangent_n_per_m: np.ndarray) -> np.ndarray:
        """k_t [N/m] of each contact from the pair law's normal tangent dF/d(delta) [N/m] at its law overlap."""
        return tangential_stiffness(normal_tangent_n_per_m, self.law.poisson)

    def tangential_residuals(self, contacts: ContactArrays, normal_tangent_n_per_m: np.ndarray) -> tuple[float, float]:
        """(max |ks_yade - k_t| / mean k_t, sum |ks_yade - k_t| / sum k_t) over the loaded frictional grain pairs
        (0, 0 without any): how far YADE's tangential stiffnesses are from the law's before this update."""
        judged = contacts.grain_pair & (contacts.overlap_m > 0)
        if not contacts.frictional_grains or not np.any(judged):
            return 0.0, 0.0
        target = self.tangential_targets(normal_tangent_n_per_m[judged])
        carried = contacts.yade_shear_stiffness_n_per_m[judged]
        return law_residual(carried, target), weighted_law_residual(carried, target)

    def impose_tangential_stiffness(self, contacts: ContactArrays, normal_tangent_n_per_m: np.ndarray,
                                    positive: np.ndarray) -> None:
        """Set kso = k_t / sqrt(un) and ks = k_t on every overlapping grain pair (walls keep Ip2's values)."""
        imposed = contacts.grain_pair & positive
        if not np.any(imposed):
            return
        stiffness = self.tangential_targets(normal_tangent_n_per_m[imposed])
        coefficient = mindlin_shear_coefficient(stiffness, contacts.overlap_m[imposed])
        for index, kso, ks in zip(np.flatnonzero(imposed).tolist(), coefficient.tolist(), stiffness.tolist()):
            physics = contacts.phys[index]
            physics.kso = kso
            physics.ks = ks

    def impose_coulomb_limit(self, contacts: ContactArrays, force_n: np.ndarray, offset_n: np.ndarray,
                             positive: np.ndarray) -> None:
        """Set each overlapping grain pair's ``tangensOfFrictionAngle`` to tan(phi) F / (F + a), so that the Coulomb
        limit of Mindlin's two-constant form, tan(phi_pair) (Fn + adhesionForce) in YADE's HertzMindlin.cpp, is the
        law's tan(phi) F at the update (with tan(phi) alone a rough contact at light load, a = F/3, slid at
        1.33 tan(phi) F: 30 deg acted as 37.6 deg; benchmarks/results/tangential_stiffness_notes.md)."""
        pairs = contacts.grain_pair & positive & (force_n + offset_n > 0)
        if not np.any(pairs):
            return
        friction = math.tan(float(O.bodies[int(contacts.body1[pairs][0])].material.frictionAngle))
        ratio = coulomb_limit_ratio(friction, force_n[pairs], offset_n[pairs])
        for index, value in zip(np.flatnonzero(pairs).tolist(), ratio.tolist()):
            contacts.phys[index].tangensOfFrictionAngle = value

    def force_offset(self, contacts: ContactArrays, tangent: np.ndarray, target: np.ndarray,
                     positive: np.ndarray) -> np.ndarray:
        """Mindlin ``adhesionForce`` [N] per contact: min(0, k u / 1.5 - F), k the law's tangent at its overlap.

        kno alone gives the secant form F (u'/u)^1.5, whose tangent 1.5 F/u is far too stiff where the
        lateral-extension offset is comparable to the geometric overlap u (a contact just formed on a loaded
        grain), and too soft for a law steeper than Hertz (a rough surface at light load, exponent e up to 2).
        Either way the force would jump at every update. With the offset a, F(u') = kno u'^1.5 - a has F and dF/du
        of the law at u, so the servo and the time stepper (which read Mindlin's kn = 1.5 kno sqrt(u)) see the law's own
        tangent. a = F (e/1.5 - 1) is positive for e > 1.5 (an attraction once u' < (a/(F + a))^(2/3) u); it is
        capped at ATTRACTIVE_OFFSET_RATIO F, which still matches e <= 2 exactly (the measured gain over the
        secant form: benchmarks/results/packing_performance_notes.md).
        """
        offset = np.zeros_like(target)
        offset[positive] = mindlin_offset(target[positive], tangent[positive], contacts.overlap_m[positive])
        return offset

    def remember_light_contacts(self, contacts: ContactArrays, law_overlap: np.ndarray, force_n: np.ndarray,
                                positive: np.ndarray) -> None:
        """After an update: the contacts whose lateral-extension offset L exceeds ``light_contact_ratio`` times their
        geometric overlap, the pair law's force, slope and curvature at their law overlap (the curvature by a
        central difference of the slope over 1e-4 of the overlap), and the contacts their L depends on, for
        :meth:`reimpose_light_contacts` (none without lateral extension or with the ratio 0)."""
        if self.light_contact_ratio <= 0 or contacts.coupling is None:
            self.light_contacts = None
            return
        offset = law_overlap - contacts.overlap_m
        light = np.flatnonzero(positive & (offset > self.light_contact_ratio * contacts.overlap_m))
        bodies = np.zeros(contacts.coupling.nbodies, dtype=bool)
        bodies[contacts.body1[light]] = bodies[contacts.body2[light]] = True
        support = np.flatnonzero(bodies[contacts.body1] | (bodies[contacts.body2] & contacts.grain_pair))
        delta, radius, partner = law_overlap[light], contacts.radius_m[light], contacts.partner_radius_m[light]
        slope = self.law.normal_stiffness(delta, radius, partner)
        curvature = self.law.normal_curvature(delta, radius, partner)
        friction = (math.tan(float(O.bodies[int(contacts.body1[0])].material.frictionAngle))
                    if contacts.frictional_grains else None)
        coupling, places = contacts.coupling.restricted(support), np.searchsorted(support, light)
        self.light_contacts = LightContacts([contacts.interactions[index] for index in light.tolist()], offset[light],
                                            delta, force_n[light], slope, curvature, friction, coupling, places,
                                            coupling.offset_matrix(places),
                                            [contacts.interactions[index] for index in support.tolist()])

    def reimpose_light_contacts(self) -> None:
        """PyRunner hook, every step: the two constants of each remembered light contact refitted to the pair law
        f(u + L) and its slope at its current overlap u (as :meth:`update` does for every contact), L from the forces
        YADE carries now at the contacts sharing a grain with a light one. f is the update's second-order expansion
        about delta_0 = u_0 + L_0, so no root solve is needed a step (its error is a third-order term in
        delta - delta_0). One Python pass over those contacts: the cost grows with their number, not the packing's."""
        light = self.light_contacts
        if light is None or not light.interactions:
            return
        support_force = [float(interaction.phys.normalForce.norm()) if interaction.isReal else 0.0
                         for interaction in light.support_interactions]
        if light.offset_matrix is not None:  # one sparse product (Eq. 6.1 is linear in F)
            light.offsets_m = light.offset_matrix @ np.array(support_force)
        else:
            light.offsets_m = light.coupling.offsets(support_force)[light.light_index]
        live = [index for index, interaction in enumerate(light.interactions) if interaction.isReal]
        if not live:
            return
        live_index = np.array(live)
        overlap = np.array([float(light.interactions[index].geom.penetrationDepth) for index in live])
        loaded = overlap > 0
        chosen, overlap = live_index[loaded], overlap[loaded]
        law_overlap = overlap + onset_offset(light.offsets_m[chosen], overlap, self.law.lateral_extension_onset)
        force, tangent = expanded_force_and_stiffness(
            light.force_n[chosen], light.stiffness_n_per_m[chosen], light.curvature_n_per_m2[chosen],
            law_overlap - light.law_overlap_m[chosen])
        gain = self.overlap_gain(overlap, law_overlap)
        if self.proportional_loading_tangent:  # the tangent the update gives every contact of such a case
            tangent = proportional_loading_tangent(tangent, force, np.where(gain > 1.0, 0.0, law_overlap - overlap))
        tangent = gain * tangent
        offset = mindlin_offset(force, tangent, overlap)
        kno = mindlin_kno(force, offset, overlap)
        limit = np.full(force.shape, np.nan)  # NaN: leave the contact's friction alone
        carries = (force + offset) > 0  # as impose_coulomb_limit: only a form that carries a force has a limit
        if light.friction_coefficient is not None:
            limit[carries] = coulomb_limit_ratio(light.friction_coefficient, force[carries], offset[carries])
        for index, value, extra, ratio in zip(chosen.tolist(), kno.tolist(), offset.tolist(), limit.tolist()):
            physics = light.interactions[index].phys
            physics.kno = value
            physics.adhesionForce = extra
            if ratio == ratio:  # not NaN
                physics.tangensOfFrictionAngle = ratio

    def _remember_wall_tangents(self, contacts: ContactArrays, law_overlap: np.ndarray, kno: np.ndarray,
                                positive: np.ndarray) -> None:
        """Ratio of the law's tangent to Mindlin's kn = 1.5 kno sqrt(un) for each loaded wall contact."""
        wall = np.isinf(contacts.partner_radius_m) & positive
        tangent = self.overlap_gain(contacts.overlap_m[wall], law_overlap[wall]) * self.law.normal_stiffness(
            law_overlap[wall], contacts.radius_m[wall], contacts.partner_radius_m[wall])
        mindlin = 1.5 * kno[wall] * np.sqrt(contacts.overlap_m[wall])
        ratios = tangent / mindlin
        self._wall_tangent_ratios = [(physics, ratio) for physics, ratio
                                     in zip(np.asarray(contacts.phys, dtype=object)[wall], ratios.tolist())]

    def impose_wall_tangent_stiffness(self) -> None:
        """PyRunner hook, every step after the InteractionLoop: wall contacts' kn = the law's tangent."""
        for physics, ratio in self._wall_tangent_ratios:
            physics.kn = physics.kn * ratio


def law_residual(yade_force_n: np.ndarray, target_force_n: np.ndarray) -> float:
    """max |F_yade - F_law| / mean F_law over the contacts the law loads (0 when there are none).

    Scaled by the mean force, not contact by contact: in a random packing grains at a wall flicker in
    and out of contact, and each re-created contact carries YADE's default for one update interval; its
    relative error is large (0.65) but its force, and its share of any stress, is tiny. For one grain
    (six equal contacts) this equals max |F_yade / F_law - 1|.
    """
    loaded = target_force_n > 0
    if not np.any(loaded):
        return 0.0
    return float(np.max(np.abs(yade_force_n - target_force_n)) / np.mean(target_force_n[loaded]))


def weighted_law_residual(yade_force_n: np.ndarray, target_force_n: np.ndarray) -> float:
    """sum |F_yade - F_law| / sum F_law: a bound on the relative error of any stress these contacts carry
    (wall force, Love-Weber), which a single flickering contact barely moves (0 when none carry force)."""
    total = float(np.sum(target_force_n[target_force_n > 0]))
    if total <= 0:
        return 0.0
    return float(np.sum(np.abs(yade_force_n - target_force_n)) / total)
