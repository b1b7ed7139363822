"""The pure half of the periodic-cell YADE adapter: :class:`analysis.stiffness_periodic.PeriodicContacts` from the
arrays of a ``yade_scripts.recording.ContactSnapshot`` of a periodic scene (duck-typed: this module never imports
YADE).

Snapshot conventions (:func:`yade_scripts.recording.contact_snapshot` with ``O.periodic``): ``grain_pairs`` (m, 2)
grain indices, ``image_shifts`` (m, 3) YADE's ``interaction.cellDist`` (integers), ``branch`` = x2 + H s - x1 with H
the cell matrix (``Cell.hSize``, cell vectors as columns), ``grain_normal_vectors`` and ``grain_shear_vectors`` the
normal and shear force on grain 2 [N], ``grain_forces`` |normal force| [N]. Mapping, as
:mod:`analysis.stiffness_snapshot` does for the walled box:

    l = |branch|, n = branch / l, f = grain_forces (n . F_n >= 0 checked: compression), T = shear vector,
    k_n = law.normal_stiffness(R1 + R2 - l + L, R1, R2)   (L the lateral-extension offsets, 0 for a pair law),

and the branch that :class:`PeriodicContacts` rebuilds from the centres, the shifts and H is checked against the
snapshot's (a wrong image shift would give a contact the length of a cell). ``law_force_mismatch`` is
max |f_law(law overlap) - f| / mean f over loaded contacts: ~1e-12 when the law is imposed everywhere (stock Hertz
in YADE is the law itself). Units: m, N, N/m.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from analysis.contact.lateral_extension import LateralCoupling
from analysis.contact.law import ContactLaw
from analysis.stiffness_lateral import law_lateral_extension
from analysis.stiffness_periodic import PeriodicContacts
from analysis.stiffness_snapshot import coulomb_limits, law_forces_for_tensile, pair_geometry

BRANCH_MISMATCH_LIMIT = 1e-9  # of the mean radius: the snapshot's branch against x2 + H s - x1


def periodic_contacts_from_snapshot(snapshot: Any, centres_m: np.ndarray, radii_m: np.ndarray, cell_m: np.ndarray,
                                    law: ContactLaw, tangential_stiffness_n_per_m: np.ndarray | None = None,
                                    with_shear_forces: bool = True,
                                    friction_coefficient: float | np.ndarray | None = None,
                                    adhesion_forces_n: np.ndarray | None = None) -> tuple[PeriodicContacts, float]:
    """(PeriodicContacts, law_force_mismatch) of one periodic snapshot; ``cell_m`` (3, 3) H with the cell vectors as
    columns. ``tangential_stiffness_n_per_m`` (m,), e.g. YADE's MindlinPhys.ks, makes it frictional (rotations
    become DOFs; the snapshot's shear forces enter the geometric terms unless ``with_shear_forces`` is False);
    ``friction_coefficient`` and ``adhesion_forces_n`` give the recorded Coulomb limits mu (f + adhesion). Raises
    ValueError for a tensile normal force or a branch that does not match the image shift."""
    radii = np.asarray(radii_m, dtype=float)
    centres = np.asarray(centres_m, dtype=float).reshape(-1, 3)
    cell = np.asarray(cell_m, dtype=float).reshape(3, 3)
    pairs = np.asarray(snapshot.grain_pairs, dtype=np.intp).reshape(-1, 2)
    branch = np.asarray(snapshot.branch, dtype=float).reshape(-1, 3)
    shifts = np.asarray(snapshot.image_shifts, dtype=float).reshape(-1, 3)
    rebuilt = centres[pairs[:, 1]] + shifts @ cell.T - centres[pairs[:, 0]]
    mismatch = float(np.max(np.abs(rebuilt - branch), initial=0.0))
    if mismatch > BRANCH_MISMATCH_LIMIT * float(np.mean(radii)):
        raise ValueError(f"a snapshot branch differs from x2 + H cellDist - x1 by {mismatch:.3g} m: wrong image shift")
    pairs, branch, length, normals, forces, r1, r2, overlap, tensile = pair_geometry(snapshot, radii)
    law_overlap, lateral = overlap, None
    if law.lateral_extension:
        coupling = LateralCoupling(pairs[:, 0], pairs[:, 1], normals, radii, np.ones(len(radii), dtype=bool),
                                   law.young_pa, law.poisson, source=law.lateral_extension_source)
        lateral, law_overlap = law_lateral_extension(law.young_pa, law.poisson, law.lateral_extension_source,
                                                     law.lateral_extension_onset, overlap, coupling.offsets(forces))
    forces = law_forces_for_tensile(law, forces, tensile, law_overlap, r1, r2)
    stiffness = np.zeros(len(pairs))
    closed = law_overlap > 0
    stiffness[closed] = law.normal_stiffness(law_overlap[closed], r1[closed], r2[closed])
    loaded = forces > 0
    mean_force = float(np.mean(forces[loaded])) if loaded.any() else 1.0
    force_mismatch = np.abs(law.normal_force(law_overlap[loaded], r1[loaded], r2[loaded]) - forces[loaded]) / mean_force
    forces = np.where(closed, forces, 0.0)  # opening contacts: see stiffness_snapshot's docstring
    shear = None
    if tangential_stiffness_n_per_m is not None and with_shear_forces:
        shear = np.asarray(snapshot.grain_shear_vectors, dtype=float).reshape(-1, 3)
    friction, limits = coulomb_limits(friction_coefficient, adhesion_forces_n, forces)
    contacts = PeriodicContacts(centres, radii, pairs, np.asarray(snapshot.image_shifts, dtype=np.intp).reshape(-1, 3),
                                cell, forces, stiffness, tangential_stiffness_n_per_m, shear, friction, limits, lateral)
    return contacts, float(np.max(force_mismatch, initial=0.0))
