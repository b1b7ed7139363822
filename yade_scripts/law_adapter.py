"""Impose the case's contact law inside YADE's Hertz-Mindlin stepping.

``Law2_ScGeom_MindlinPhys_Mindlin`` computes Fn = kno * un^(3/2) from the total overlap un
and reads ``kno`` per interaction. Setting kno = F_law(un) / un^(3/2) on an interaction
makes it carry the force of any law of :mod:`analysis.contact` at that overlap. Two uses:

* walls: ``Ip2_FrictMat_FrictMat_MindlinPhys`` treats a Box contact as sphere-sphere with
  R* = R/2 (0.7071 x Hertz), and every new contact gets that default again, so every
  wall contact is re-imposed at every update and checked by the law residual;
* custom laws (Tatara, roughness, lateral extension): every contact is re-imposed. In assemblies they use
  Mindlin's ``includeAdhesion`` as a second constant, Fn = kno un^(3/2) - adhesionForce, so that both the
  force and the tangent match the law at each update (:meth:`LawAdapter.force_offset`).

The law residual max |F_yade - F_law(un)| / mean F_law is part of every equilibrium test, so no
contact can carry a stale or default stiffness at a recorded state.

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

from dataclasses import dataclass

import numpy as np
from yade import O

from analysis.contact.law import ContactLaw


@dataclass
class ContactArrays:
    """Snapshot of the real interactions that the law governs."""

    interactions: list
    overlap_m: np.ndarray
    radius_m: np.ndarray
    partner_radius_m: np.ndarray
    yade_force_n: np.ndarray
    body1: np.ndarray
    body2: np.ndarray
    normals: np.ndarray


# Largest attractive offset a / F (see force_offset): 1/3 matches the tangent of laws up to force exponent 2
# (rough_power's light-load branch); a contact then turns attractive only if its overlap falls below 0.4 of
# the updated one before the next update, and at most by F/3.
ATTRACTIVE_OFFSET_RATIO = 1.0 / 3.0
SELF_CONSISTENT_ITERATIONS = 8  # at most, per update, of the lateral-extension coupling
SELF_CONSISTENT_CHANGE = 1e-12  # relative force change that ends them (LawAdapter.self_consistent_change)


class LawAdapter:
    """Keeps every governed interaction's ``kno`` consistent with ``law``."""

    def __init__(self, law: ContactLaw, wall_ids: set[int], radius_by_body: np.ndarray,
                 deformable_by_body: np.ndarray, force_offsets: bool = False):
        self.law = law
        # With Law2...Mindlin.includeAdhesion, Fn = kno un^1.5 - adhesionForce: two constants per contact
        # (see update) so that both the force and the tangent match the law at the update.
        self.force_offsets = force_offsets
        self.wall_ids = set(wall_ids)
        self.radius_by_body = radius_by_body
        self.deformable_by_body = deformable_by_body
        # Stock Hertz is exact between grains: only wall contacts need imposing then.
        self.governs_all_contacts = not law.is_stock_hertz
        # Non-Hertz laws also give the servo their own tangent stiffness (see module docstring).
        self.needs_tangent_servo = not law.is_stock_hertz
        self._wall_tangent_ratios: list[tuple[object, float]] = []
        self.stress_weighted_residual = 0.0  # of the last update (see weighted_law_residual)
        self.self_consistent_change = SELF_CONSISTENT_CHANGE  # see self_consistent_forces

    def governed_interactions(self) -> list:
        """The real interactions the law governs, fetched without a Python pass over virtual ones: for
        stock Hertz only the walls' contacts (``withBody``), else every real interaction."""
        if self.governs_all_contacts:
            return O.interactions.all(True)
        return [interaction for wall in self.wall_ids for interaction in O.interactions.withBody(wall)]

    def gather(self) -> ContactArrays:
        interactions = self.governed_interactions()
        count = len(interactions)
        overlap = np.empty(count)
        radius = np.empty(count)
        partner = np.empty(count)
        force = np.empty(count)
        body1 = np.empty(count, dtype=int)
        body2 = np.empty(count, dtype=int)
        normals = np.empty((count, 3))
        for index, interaction in enumerate(interactions):
            id1, id2 = interaction.id1, interaction.id2
            if id1 in self.wall_ids:  # keep the grain first: its radius is the law's R
                id1, id2 = id2, id1
            body1[index], body2[index] = id1, id2
            overlap[index] = float(interaction.geom.penetrationDepth)
            radius[index] = self.radius_by_body[id1]
            partner[index] = np.inf if id2 in self.wall_ids else self.radius_by_body[id2]
            force[index] = float(interaction.phys.normalForce.norm())
            normal = interaction.geom.normal
            normals[index] = (float(normal[0]), float(normal[1]), float(normal[2]))
        return ContactArrays(interactions, overlap, radius, partner, force, body1, body2, normals)

    def law_overlaps(self, contacts: ContactArrays, forces_n: np.ndarray | None = None) -> np.ndarray:
        """Overlap [m] at which the pair law is evaluated: geometric, plus the lateral-extension offsets that
        the contact forces ``forces_n`` (default: YADE's current ones) give."""
        overlap = contacts.overlap_m
        if self.law.lateral_extension:
            from analysis.contact import lateral_extension

            overlap = overlap + lateral_extension.contact_offsets(
                contacts.body1, contacts.body2, contacts.normals,
                contacts.yade_force_n if forces_n is None else forces_n,
                self.radius_by_body, self.deformable_by_body, self.law.young_pa, self.law.poisson,
                source=self.law.lateral_extension_source)
        return overlap

    def self_consistent_forces(self, contacts: ContactArrays, law_overlap: np.ndarray, target: np.ndarray,
                               tangent: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Fixed point F = F_law(u + offsets(F)) at the current geometry (lateral extension only); returns the
        law overlaps, forces and (if asked for) tangents at it.

        The offsets of a contact depend on the forces at the grains' other contacts; imposing forces computed
        from YADE's previous ones leaves the coupling one iteration behind at every update, which at high
        stress kept the law residual near its tolerance. The iterations stop at a relative force change of
        ``self_consistent_change``: its default is for the single grain and the lattices, whose law
        tolerances go down to 1e-10; random packings stop at 1e-9 (packing.RANDOM_SELF_CONSISTENT_CHANGE).
        """
        if not self.law.lateral_extension:
            return law_overlap, target, tangent
        for _ in range(SELF_CONSISTENT_ITERATIONS):
            law_overlap = self.law_overlaps(contacts, target)
            updated, tangent = self.evaluate(contacts, law_overlap, tangent is not None)
            change = np.max(np.abs(updated - target)) / max(float(np.mean(np.abs(target))), 1e-300)
            target = updated
            if change < self.self_consistent_change:
                break
        return law_overlap, target, tangent

    def evaluate(self, contacts: ContactArrays, law_overlap: np.ndarray,
                 with_tangent: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """:meth:`contact_forces` and, if asked, the law's tangents [N/m] from one evaluation of the law."""
        if not with_tangent:
            return self.contact_forces(contacts, law_overlap), None
        force, tangent = self.law.normal_force_and_stiffness(law_overlap, contacts.radius_m, contacts.partner_radius_m)
        geometric = contacts.overlap_m > 0
        return np.where(geometric, force, 0.0), np.where(geometric, tangent, 0.0)

    def contact_forces(self, contacts: ContactArrays, law_overlap: np.ndarray) -> np.ndarray:
        """Law force [N] at ``law_overlap``, zero where the spheres do not overlap geometrically.

        The lateral-extension offset corrects the overlap of an existing contact; a pair whose gap is smaller
        than the offset (a bulge reaching a neighbour) is no contact in YADE and can carry no force, so it
        must not count in the law residual either (at 100 MPa such pairs kept it above its tolerance)."""
        force = self.law.normal_force(law_overlap, contacts.radius_m, contacts.partner_radius_m)
        return np.where(contacts.overlap_m > 0, force, 0.0)

    def target_forces(self, contacts: ContactArrays) -> np.ndarray:
        """Force [N] the law gives each contact at its overlap (plus lateral-extension offsets)."""
        return self.contact_forces(contacts, self.law_overlaps(contacts))

    def update(self) -> float:
        """Re-impose the law on every governed contact; returns the law residual before the update."""
        contacts = self.gather()
        if not contacts.interactions:
            self._wall_tangent_ratios = []
            self.stress_weighted_residual = 0.0
            return 0.0
        law_overlap = self.law_overlaps(contacts)
        target, tangent = self.evaluate(contacts, law_overlap, self.force_offsets)
        residual = law_residual(contacts.yade_force_n, target)
        self.stress_weighted_residual = weighted_law_residual(contacts.yade_force_n, target)
        law_overlap, target, tangent = self.self_consistent_forces(contacts, law_overlap, target, tangent)
        positive = contacts.overlap_m > 0
        # kno only scales un^(3/2); at un <= 0 any finite value is harmless, keep the old one.
        kno = np.zeros_like(target)
        if self.force_offsets:
            offset = self.force_offset(contacts, tangent, target, positive)
            kno[positive] = (target[positive] + offset[positive]) / contacts.overlap_m[positive] ** 1.5
            for interaction, value, extra, is_positive in zip(contacts.interactions, kno, offset, positive):
                if is_positive:
                    interaction.phys.kno = float(value)
                    interaction.phys.adhesionForce = float(extra)
        else:
            kno[positive] = target[positive] / contacts.overlap_m[positive] ** 1.5
            for interaction, value, is_positive in zip(contacts.interactions, kno, positive):
                if is_positive:
                    interaction.phys.kno = float(value)
        if self.needs_tangent_servo:
            self._remember_wall_tangents(contacts, law_overlap, kno, positive)
        return residual

    def force_offset(self, contacts: ContactArrays, tangent: np.ndarray, target: np.ndarray,
                     positive: np.ndarray) -> np.ndarray:
        """Mindlin ``adhesionForce`` [N] per contact: min(0, k u / 1.5 - F), k the law's tangent at its overlap.

        kno alone gives the secant form F (u'/u)^1.5, whose tangent 1.5 F/u is far too stiff where the
        lateral-extension offset is comparable to the geometric overlap u (a contact just formed on a loaded
        grain), and too soft for a law steeper than Hertz (a rough surface at light load, exponent e up to 2).
        Either way the force jumps at every update: the packing kept collapsing with lateral extension, and a
        rough law needed damping 0.7 and 2.5-7x Hertz's steps, with law residuals ~3e-3 that bounded K0 to
        only ~30 % at probes of 1e-2. With the offset a, F(u') = kno u'^1.5 - a has F and dF/du of the law at
        u, so the servo and the time stepper (which read Mindlin's kn = 1.5 kno sqrt(u)) see the law's own
        tangent. a = F (e/1.5 - 1) is positive for e > 1.5 (an attraction once u' < (a/(F + a))^(2/3) u); it is
        capped at ATTRACTIVE_OFFSET_RATIO F, which still matches e <= 2 exactly.
        Measured (N = 300, 0.1-100 MPa, benchmarks/results/packing_performance_notes.md): Hertz + rough_power
        13 s at damping 0.2 against 34 s at 0.7 in the secant form, law residual 1e-6-1e-5 against 2e-3.
        """
        offset = np.zeros_like(target)
        u = contacts.overlap_m[positive]
        offset[positive] = np.minimum(ATTRACTIVE_OFFSET_RATIO * target[positive],
                                      tangent[positive] * u / 1.5 - target[positive])
        return offset

    def _remember_wall_tangents(self, contacts: ContactArrays, law_overlap: np.ndarray, kno: np.ndarray,
                                positive: np.ndarray) -> None:
        """Ratio of the law's tangent to Mindlin's kn = 1.5 kno sqrt(un) for each loaded wall contact."""
        wall = np.isinf(contacts.partner_radius_m) & positive
        tangent = self.law.normal_stiffness(law_overlap[wall], contacts.radius_m[wall], contacts.partner_radius_m[wall])
        mindlin = 1.5 * kno[wall] * np.sqrt(contacts.overlap_m[wall])
        ratios = tangent / mindlin
        self._wall_tangent_ratios = [(interaction, float(ratio)) for interaction, ratio
                                     in zip(np.asarray(contacts.interactions, dtype=object)[wall], ratios)]

    def impose_wall_tangent_stiffness(self) -> None:
        """PyRunner hook, every step after the InteractionLoop: wall contacts' kn = the law's tangent."""
        for interaction, ratio in self._wall_tangent_ratios:
            interaction.phys.kn = interaction.phys.kn * ratio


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
