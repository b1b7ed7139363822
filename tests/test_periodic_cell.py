"""The periodic boundary without YADE: the packing.boundary field and its errors, labels and families, and the pure
snapshot -> PeriodicContacts adapter against closed forms (analysis.stiffness_periodic_snapshot)."""
from types import SimpleNamespace

import numpy as np
import pytest

from analysis import lattice, single_grain
from analysis.cases import expand_sweep
from analysis.contact import law as contact_law
from analysis.schema import CaseError
from analysis.stiffness_periodic import periodic_tangent_moduli
from analysis.stiffness_periodic_packings import fcc_cell, simple_cubic_cell
from analysis.stiffness_periodic_snapshot import periodic_contacts_from_snapshot

RADIUS_M = 1e-3
LAW = contact_law.make_law({"base": "hertz"}, 2.0 * 29e9 * 1.2, 0.2)


def case(**packing_table):
    return {"case": {"name": "p"}, "packing": packing_table,
            "loading": {"ranges": [{"sigma_min_pa": 1e5, "sigma_max_pa": 1e7, "n_levels": 3}]}}


@pytest.mark.parametrize("table, label, family", [
    ({"kind": "simple_cubic", "lattice_cells": 3, "boundary": "periodic"}, "simple_cubic_k3_N27_periodic",
     "simple_cubic_periodic"),
    ({"kind": "fcc", "lattice_cells": 2, "boundary": "periodic"}, "fcc_m2_N32_periodic", "fcc_periodic"),
    ({"kind": "random", "n_grains": 1000, "boundary": "periodic"}, "random_mono_N1000_periodic",
     "random_mono_periodic"),
    ({"kind": "random", "n_grains": 1000}, "random_mono_N1000", "random_mono"),  # walls: the default, unchanged
])
def test_periodic_labels_and_families(table, label, family):
    (run,) = expand_sweep(case(**table))
    assert run.packing_label == label and run.packing_family == family
    assert run.packing.boundary == table.get("boundary", "walls")


@pytest.mark.parametrize("table, field", [
    ({"kind": "single_grain", "boundary": "periodic"}, "packing.boundary"),  # one grain: walls only
    ({"kind": "simple_cubic", "lattice_cells": 2, "boundary": "periodic"}, "packing.lattice_cells"),
    ({"kind": "fcc", "lattice_cells": 1, "boundary": "periodic"}, "packing.lattice_cells"),
    ({"kind": "random", "boundary": "periodic", "shear_probe": True}, "packing.shear_probe"),
    ({"kind": "random", "boundary": "periodic", "compaction": "walls"}, "packing.compaction"),
    ({"kind": "random", "boundary": "periodic", "friction_deg": 30.0}, "loading.sliding_contacts"),
    ({"kind": "random", "boundary": "box"}, "packing.boundary"),
    ({"kind": "random", "boundary": "periodic", "compaction": "enthalpy_minimisation",
      "preparation_friction_deg": 20.0}, "packing.preparation_friction_deg"),
])
def test_what_a_periodic_cell_cannot_do_is_one_clear_error(table, field):
    with pytest.raises(CaseError) as error:
        expand_sweep(case(**table))
    assert error.value.field == field


@pytest.mark.parametrize("packing_extra, law, field", [
    ({"compaction": "enthalpy_minimisation", "preparation_law": "case"}, {"base": "tatara"}, "packing.preparation_law"),
    ({}, {"base": "hertz", "roughness": "rough_power"}, "numerics.level_approach"),
    ({"friction_deg": 30.0}, {"base": "hertz"}, "numerics.level_approach"),
])
def test_enthalpy_minimisation_is_for_frictionless_hertz_only(packing_extra, law, field):
    """The minimiser knows the Hertz energy of frictionless grains: any other law or friction is one clear error."""
    config = case(kind="random", **packing_extra)
    config["law"] = law
    if field == "numerics.level_approach":
        config["numerics"] = {"level_approach": "enthalpy_minimisation"}
    with pytest.raises(CaseError) as error:
        expand_sweep(config)
    assert error.value.field == field


def snapshot_of(packing, law=LAW):
    """A ContactSnapshot-like record of a synthetic periodic state, forces from the law (what YADE would hold)."""
    pairs, shifts = np.asarray(packing.pairs), np.asarray(packing.image_shifts)
    branch = packing.centres_m[pairs[:, 1]] + shifts @ packing.cell_m.T - packing.centres_m[pairs[:, 0]]
    length = np.linalg.norm(branch, axis=1)
    overlap = 2.0 * RADIUS_M - length
    force = law.normal_force(overlap, RADIUS_M, RADIUS_M)
    normal = branch / length[:, None]
    return SimpleNamespace(grain_pairs=pairs, image_shifts=shifts, branch=branch, grain_forces=force,
                           grain_normal_vectors=force[:, None] * normal, grain_shear_vectors=np.zeros_like(branch))


@pytest.mark.parametrize("force_n", [0.04, 4.0])
def test_snapshot_adapter_gives_the_simple_cubic_single_grain_modulus(force_n):
    """SC k = 3 in its periodic cell: the equal-stress K of the adapted snapshot is the single grain's tangent K0 at
    the same stress (sigma = f / d^2), to 1e-9; every chain has one contact across the cell boundary."""
    packing = simple_cubic_cell(LAW, force_n, RADIUS_M, 3)
    snapshot = snapshot_of(packing)
    assert np.count_nonzero(np.any(snapshot.image_shifts != 0, axis=1)) == 27
    contacts, mismatch = periodic_contacts_from_snapshot(snapshot, packing.centres_m, packing.radii_m,
                                                         packing.cell_m, LAW)
    assert mismatch < 1e-12
    moduli = periodic_tangent_moduli(contacts, floppy="project")
    stress = float(np.trace(moduli.stress_pa) / 3.0)
    assert moduli.bulk_modulus_equal_stress_pa == pytest.approx(
        single_grain.tangent_bulk_modulus(LAW, stress, RADIUS_M), rel=1e-9)


def test_snapshot_adapter_gives_the_fcc_bulk_modulus():
    """fcc m = 2 at overlap 1e-3 R: K equals lattice.fcc_bulk_tangent_modulus to 1e-9 (equal strain and stress)."""
    packing = fcc_cell(LAW, 2, RADIUS_M, 1e-3)
    contacts, _ = periodic_contacts_from_snapshot(snapshot_of(packing), packing.centres_m, packing.radii_m,
                                                  packing.cell_m, LAW)
    moduli = periodic_tangent_moduli(contacts)
    stress = float(np.trace(moduli.stress_pa) / 3.0)
    closed = lattice.fcc_bulk_tangent_modulus(LAW, stress, RADIUS_M)
    assert moduli.bulk_modulus_equal_stress_pa == pytest.approx(closed, rel=1e-9)
    assert moduli.bulk_modulus_equal_strain_pa == pytest.approx(closed, rel=1e-9)


def test_snapshot_adapter_refuses_a_branch_without_its_image_shift():
    """A snapshot whose branch ignores cellDist (x2 - x1 across the cell) is refused, not turned into a contact of
    the cell's length."""
    packing = simple_cubic_cell(LAW, 1.0, RADIUS_M, 3)
    snapshot = snapshot_of(packing)
    pairs = snapshot.grain_pairs
    snapshot.branch = packing.centres_m[pairs[:, 1]] - packing.centres_m[pairs[:, 0]]
    with pytest.raises(ValueError, match="image shift"):
        periodic_contacts_from_snapshot(snapshot, packing.centres_m, packing.radii_m, packing.cell_m, LAW)
