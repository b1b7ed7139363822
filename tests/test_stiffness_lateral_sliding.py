"""The stiffness kernel's lateral-extension (Poisson-corrected) coupling and its contacts at the Coulomb limit
(analysis.stiffness_lateral, analysis.stiffness_sliding) against the analytic single grain, a derived simple-cubic
closed form and finite differences of Newton-equilibrated coupled and return-mapping states (pure Python)."""
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.contact.tangential import mindlin_stiffness_ratio
from analysis import lattice, single_grain
from analysis import stiffness_friction_packings as friction_packings
from analysis import stiffness_lateral as lateral
from analysis import stiffness_matrix as sm
from analysis import stiffness_packings as packings
from analysis import stiffness_snapshot as snapshots
from analysis.contact.law import make_law

R = 1.0e-3


def coupled_law(nu, base="hertz", source="equation_6_1", onset="contact"):
    return make_law({"base": base, "lateral_extension": True, "lateral_extension_source": source,
                     "lateral_extension_onset": onset}, 2 * 29.0e9 * (1 + nu), nu)


def simple_cubic_tangent(law, force_n, cells):
    """Derived here (lattice.py has only the probe secant): every SC contact carries F and has four perpendicular
    neighbours per grain, so L = 2U(F) at a wall and 4U(F) at a pair; s = 2kR - 2(d_w - 2U) - (k-1)(d_gg - 4U),
    sigma = k^2 F / s^2, eps_v = -3 ln s and K = (d sigma/dF) / (d eps_v/dF) with
    ds/dF = -2(1/k_w - 2U') - (k-1)(1/k_gg - 4U'). The SC response is affine and its normals do not turn."""
    expansion, slope = lateral.expansion_and_slope(np.array([force_n]), np.array([R]), law.young_pa, law.poisson,
                                                   law.lateral_extension_source)
    u, du = float(expansion[0]), float(slope[0])
    wall, pair = float(law.overlap_from_force(force_n, R)), float(law.overlap_from_force(force_n, R, R))
    side = 2 * cells * R - 2 * (wall - 2 * u) - (cells - 1) * (pair - 4 * u)
    side_rate = (-2 * (1 / float(law.normal_stiffness(wall, R)) - 2 * du)
                 - (cells - 1) * (1 / float(law.normal_stiffness(pair, R, R)) - 4 * du))
    stress_rate = cells ** 2 / side ** 2 - 2 * cells ** 2 * force_n * side_rate / side ** 3
    return stress_rate / (-3 * side_rate / side)


# ------------------------------------------------------------------------------------------ lateral extension

@pytest.mark.parametrize("source", ["equation_6_1", "fem"])
@pytest.mark.parametrize("nu", [0.1, 0.3, 0.49])
@pytest.mark.parametrize("stress", [1e5, 1e6, 1e7])
def test_single_grain_with_lateral_extension_matches_analytic_tangent(source, nu, stress):
    """single_grain.tangent_bulk_modulus (K0 = d sigma/d eps_v with delta = delta_law(F) - 2U(F)); the pair law's
    tangent alone (coupling ignored) is off by k dL/dF, ~1e-3 to 1e-2 here."""
    law = coupled_law(nu, source=source)
    state = single_grain.grain_state(law, stress, R)
    contacts = packings.contacts_from_law(law, packings.simple_cubic(law, state.wall_force_n, R, 1))
    assert_allclose(contacts.wall_forces_n, state.wall_force_n, rtol=1e-11)  # the fixed point F = F(delta + L)
    result = sm.tangent_moduli(contacts)
    reference = single_grain.tangent_bulk_modulus(law, stress, R)
    assert result.bulk_modulus_equal_strain_pa == pytest.approx(reference, rel=1e-6)
    assert result.bulk_modulus_equal_stress_pa == pytest.approx(reference, rel=1e-6)
    uncoupled = sm.tangent_moduli(replace(contacts, lateral_extension=None))
    assert abs(uncoupled.bulk_modulus_equal_strain_pa / reference - 1) > 5e-4


@pytest.mark.parametrize("base", ["hertz", "tatara"])
@pytest.mark.parametrize("source", ["equation_6_1", "fem"])
@pytest.mark.parametrize("nu", [0.1, 0.3, 0.49])
@pytest.mark.parametrize("cells", [2, 3])
def test_simple_cubic_with_lateral_extension_matches_derived_closed_form(base, source, nu, cells):
    law = coupled_law(nu, base, source)
    for force in (0.1, 1.0, 10.0):
        result = sm.tangent_moduli(packings.contacts_from_law(law, packings.simple_cubic(law, force, R, cells)))
        reference = simple_cubic_tangent(law, force, cells)
        assert result.bulk_modulus_equal_strain_pa == pytest.approx(reference, rel=1e-6)
        assert result.bulk_modulus_equal_stress_pa == pytest.approx(reference, rel=1e-6)
        if source == "equation_6_1":  # lattice.simple_cubic_state (Eq. 6.1 offsets): its secant, probe 1e-5
            probe = lattice.probe_bulk_modulus(lattice.simple_cubic_state, law, result.wall_stress_pa[0], R, 1e-5,
                                               cells)
            assert probe == pytest.approx(reference, rel=1e-6)


def test_fem_expansion_slope_is_the_derivative_of_the_tabulated_u():
    law = coupled_law(0.3, source="fem")
    forces = np.array([1e-3, 0.05, 0.7, 3.0, 40.0])
    expansion, slope = lateral.expansion_and_slope(forces, np.full(5, R), law.young_pa, 0.3, "fem")
    step = 1e-6 * forces
    upper, _ = lateral.expansion_and_slope(forces + step, np.full(5, R), law.young_pa, 0.3, "fem")
    lower, _ = lateral.expansion_and_slope(forces - step, np.full(5, R), law.young_pa, 0.3, "fem")
    assert_allclose(slope, (upper - lower) / (2 * step), rtol=1e-6)
    linear, linear_slope = lateral.expansion_and_slope(forces, np.full(5, R), law.young_pa, 0.3)
    assert_allclose(linear_slope, linear / forces, rtol=1e-12)
    assert np.max(np.abs(slope / linear_slope - 1)) > 1e-2  # the FEM U is not Eq. 6.1's


@pytest.fixture(scope="module")
def coupled_fcc():
    """63-grain jittered FCC with the Poisson-corrected Hertz law (nu = 0.3), 5e-3 R initial overlap (~7.6 MPa)."""
    law = coupled_law(0.3)
    return law, packings.fcc(law, (5, 5, 5), R, 5e-3, radius_jitter=3e-4, seed=3)


def test_coupled_fcc_matches_finite_differences_and_needs_the_normal_rotation_term(coupled_fcc):
    """Central differences (eps = 1e-6) of Newton-equilibrated coupled states: measured 1.4e-9 of max M with the
    exact linearisation, 1.7e-5 without the d sin^2 term, 1.3e-2 with the pair-law tangent alone."""
    law, packing = coupled_fcc
    contacts = packings.contacts_from_law(law, packing)
    reference = packings.finite_difference_moduli(law, packing, 1e-6)
    scale = np.abs(reference).max()
    error = np.abs(sm.tangent_moduli(contacts).stiffness_pa - reference).max() / scale
    without_rotation = np.abs(sm.tangent_moduli(contacts, lateral_rotation=False).stiffness_pa - reference).max() / scale
    uncoupled = np.abs(sm.tangent_moduli(replace(contacts, lateral_extension=None)).stiffness_pa - reference).max() / scale
    assert error < 1e-7
    assert without_rotation > 1e-6 and without_rotation > 100 * error
    assert uncoupled > 1e-3


def test_coupled_eigen_paths_agree(coupled_fcc, monkeypatch):
    """Dense sym(K) of the condensed matrix and ARPACK shift-invert through the bordered LU (nearly symmetric K)."""
    law, packing = coupled_fcc
    contacts = packings.contacts_from_law(law, packing)
    dense = sm.tangent_moduli(contacts)
    monkeypatch.setattr(lateral, "DENSE_EIGEN_LIMIT", 10)
    sparse = sm.tangent_moduli(contacts)
    assert_allclose(sparse.smallest_eigenvalues_n_per_m[:3], dense.smallest_eigenvalues_n_per_m[:3], rtol=1e-6)
    assert_allclose(sparse.stiffness_pa, dense.stiffness_pa, rtol=1e-12)
    assert not dense.indefinite


def wall_snapshot(contacts, packing, lengths_m):
    """A duck-typed ContactSnapshot of a reference packing's contacts, the pairs' centre distances ``lengths_m``."""
    arms = -(packing.radii_m[contacts.wall_grains] - 1e-7)[:, None] * sm.WALL_NORMALS[contacts.wall_index]
    axis = contacts.wall_index // 2
    overlaps = packing.radii_m[contacts.wall_grains] - (packing.box_sides_m[axis] / 2
                                                       - np.abs(packing.centres_m[contacts.wall_grains, axis]))
    return SimpleNamespace(grain_pairs=contacts.pairs, grain_forces=contacts.forces_n,
                           grain_normal_vectors=contacts.forces_n[:, None] * contacts.normals,
                           branch=lengths_m[:, None] * contacts.normals,
                           grain_shear_vectors=np.zeros((len(contacts.pairs), 3)),
                           wall_grains=contacts.wall_grains, wall_forces=contacts.wall_forces_n, wall_arms=arms,
                           wall_overlaps=overlaps)


def test_coupled_snapshot_round_trip(coupled_fcc):
    """contacts_from_snapshot rebuilds the offsets from the snapshot's forces and evaluates k at delta + L."""
    law, packing = coupled_fcc
    contacts = packings.contacts_from_law(law, packing)
    converted, mismatch = snapshots.contacts_from_snapshot(wall_snapshot(contacts, packing, contacts.lengths_m),
                                                           packing.centres_m, packing.radii_m, packing.box_sides_m, law)
    assert mismatch < 1e-9 and converted.lateral_extension == contacts.lateral_extension
    assert_allclose(converted.stiffness_n_per_m, contacts.stiffness_n_per_m, rtol=1e-9)
    assert_allclose(converted.wall_stiffness_n_per_m, contacts.wall_stiffness_n_per_m, rtol=1e-9)
    assert_allclose(sm.tangent_moduli(converted).stiffness_pa, sm.tangent_moduli(contacts).stiffness_pa, rtol=1e-8)


def test_snapshot_unloads_a_contact_that_opened_during_the_step(coupled_fcc):
    """A contact YADE still loads whose snapshot overlap is <= 0 (it opened during the step) has no law tangent;
    the coupled kernel needs k > 0 at every loaded contact, so the snapshot unloads it and counts its force in the
    mismatch: the moduli exist, and its force is what the mismatch reports (~F / mean F)."""
    law, packing = coupled_fcc
    contacts = packings.contacts_from_law(law, packing)
    pair = int(np.argmin(contacts.forces_n + np.where(contacts.forces_n > 0, 0, np.inf)))
    r1, r2 = packing.radii_m[contacts.pairs[pair]]
    lengths = contacts.lengths_m.copy()
    lengths[pair] = r1 + r2 + 1e-12  # opened by a picometre
    forces = contacts.forces_n
    converted, mismatch = snapshots.contacts_from_snapshot(wall_snapshot(contacts, packing, lengths), packing.centres_m,
                                                           packing.radii_m, packing.box_sides_m, law)
    assert converted.forces_n[pair] == 0.0 and converted.stiffness_n_per_m[pair] == 0.0
    mean = np.mean(np.r_[forces[forces > 0], contacts.wall_forces_n[contacts.wall_forces_n > 0]])
    assert_allclose(mismatch, forces[pair] / mean, rtol=1e-6)
    assert np.isfinite(sm.tangent_moduli(converted).bulk_modulus_equal_stress_pa)


def test_frictional_single_grain_with_lateral_extension_is_the_frictionless_one():
    law = coupled_law(0.3)
    state = single_grain.grain_state(law, 1e6, R)
    contacts = packings.contacts_from_law(law, packings.simple_cubic(law, state.wall_force_n, R, 1), tangential_ratio=0.9)
    frictionless = packings.contacts_from_law(law, packings.simple_cubic(law, state.wall_force_n, R, 1))
    assert_allclose(sm.tangent_moduli(contacts).stiffness_pa, sm.tangent_moduli(frictionless).stiffness_pa, rtol=1e-10)


# ------------------------------------------------------------------------------------------ Coulomb limit

NU = 0.2
MINDLIN = float(mindlin_stiffness_ratio(NU))


@pytest.fixture(scope="module")
def sheared_state():
    """Jittered 63-grain FCC (Hertz, ~0.58 MPa), mu = 0.1, k_t = Mindlin ratio x k_n, sheared quasi-statically
    by eps_xx = -eps_yy = 4e-5 in two return-mapping steps: 15 of 240 contacts end on the Coulomb cone."""
    law = make_law({"base": "hertz"}, 2 * 29.0e9 * (1 + NU), NU)
    packing = packings.fcc(law, (5, 5, 5), R, 1e-3, radius_jitter=3e-4, seed=3)
    start = friction_packings.FrictionalState(packing, np.zeros((len(packing.pairs), 3)),
                                              MINDLIN * packings.contacts_from_law(law, packing).stiffness_n_per_m, 0.1)
    return law, friction_packings.load_path(law, start, np.array([4e-5, -4e-5, 0.0]), 2)


@pytest.mark.parametrize("mode", ["+x", "+xy", "-xy", "isotropic_strain"])
def test_slip_branch_matches_finite_differences_of_return_mapping_states(sheared_state, mode):
    """Richardson one-sided differences (h = 1e-8) of Newton equilibria of the return-mapping law: the slip
    branch within 1e-6 (measured 1.3e-8 to 1.4e-7); the sticking response is 4 % (+x) and 10 % (+xy) off where
    contacts keep sliding, and exact where they all unload (-xy, isotropic compression)."""
    law, state = sheared_state
    contacts = friction_packings.frictional_contacts(law, state)
    slip = sm.tangent_moduli(contacts, sliding="slip", floppy="project")
    stick = sm.tangent_moduli(contacts, floppy="project")
    outcome = next(o for o in slip.branch_outcomes if o.mode == mode)
    direction = outcome.strain
    reference = friction_packings.stress_rate_by_differences(law, state, direction, 1e-8)
    scale = np.abs(reference).max()
    assert outcome.converged and slip.branches_converged
    assert np.abs(outcome.stress_rate_pa - reference).max() / scale < 1e-6
    stick_error = np.abs(stick.stiffness_pa @ direction - reference).max() / scale
    if outcome.sliding_contacts:
        assert stick_error > 1e-2
    else:
        assert stick_error < 1e-6


def test_branch_report_and_moduli(sheared_state):
    law, state = sheared_state
    contacts = friction_packings.frictional_contacts(law, state)
    slip = sm.tangent_moduli(contacts, sliding="slip", floppy="project")
    stick = sm.tangent_moduli(contacts, floppy="project")
    assert slip.contacts_at_limit == 15 and stick.contacts_at_limit == 15 and stick.sliding == "stick"
    outcomes = {o.mode: o for o in slip.branch_outcomes}
    assert outcomes["+xy"].sliding_contacts == 15 and outcomes["-xy"].sliding_contacts == 0
    # loading along the prior shear slides, the reverse unloads: G+ < G- = stick; the symmetric probe is the mean
    assert outcomes["+xy"].modulus_pa < 0.95 * outcomes["-xy"].modulus_pa  # measured 529 vs 584 MPa
    assert outcomes["-xy"].modulus_pa == pytest.approx(stick.deviatoric_moduli_pa[0], rel=1e-9)
    assert slip.deviatoric_moduli_pa[0] == pytest.approx((outcomes["+xy"].modulus_pa + outcomes["-xy"].modulus_pa) / 2,
                                                         rel=1e-12)
    assert slip.deviatoric_moduli_loading_pa[0] == pytest.approx(outcomes["+xy"].modulus_pa, rel=1e-12)
    # isotropic compression unloads every sliding contact here: K0 of the loading path = the sticking K
    assert slip.bulk_modulus_equal_strain_pa == pytest.approx(stick.bulk_modulus_equal_strain_pa, rel=1e-9)
    assert slip.bulk_modulus_equal_stress_pa == pytest.approx(stick.bulk_modulus_equal_stress_pa, rel=1e-9)
    assert slip.stiffness_pa[0, 0] < stick.stiffness_pa[0, 0]  # +x keeps them sliding


def test_branch_non_convergence_is_reported(sheared_state):
    law, state = sheared_state
    contacts = friction_packings.frictional_contacts(law, state)
    capped = sm.tangent_moduli(contacts, sliding="slip", floppy="project", max_branch_iterations=1)
    assert not capped.branches_converged
    assert any(not o.converged for o in capped.branch_outcomes if o.iterations > 1 or o.mode == "-xy")


def test_slip_without_contacts_at_the_limit_is_stick(sheared_state):
    law, state = sheared_state
    contacts = replace(friction_packings.frictional_contacts(law, state),
                       friction_coefficients=np.full(len(state.packing.pairs), 10.0))
    slip = sm.tangent_moduli(contacts, sliding="slip", floppy="project")
    stick = sm.tangent_moduli(contacts, floppy="project")
    assert slip.contacts_at_limit == 0
    assert_allclose(slip.stiffness_pa, stick.stiffness_pa, rtol=1e-12)
    assert slip.deviatoric_moduli_pa == pytest.approx(stick.deviatoric_moduli_pa, rel=1e-10)


def test_coulomb_limit_with_adhesion_offsets():
    """YADE's Mindlin with includeAdhesion slides at mu (f + adhesionForce): a contact with |T| = mu f is then
    inside the cone."""
    law = make_law({"base": "hertz"}, 2 * 29.0e9 * (1 + NU), NU)
    contacts = packings.contacts_from_law(law, packings.simple_cubic(law, 1.0, R, 2), MINDLIN,
                                          friction_coefficient=0.5)
    tangent = np.cross(contacts.normals, [0.3, 0.5, 0.7])
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    at_cone = replace(contacts, shear_forces_n=0.5 * contacts.forces_n[:, None] * tangent)
    assert at_cone.at_coulomb_limit().all()
    assert not replace(at_cone, coulomb_limits_n=0.5 * (at_cone.forces_n + 0.1)).at_coulomb_limit().any()


def test_phased_onset_rows_match_finite_differences_of_a_random_packing():
    """The phased onset (law.lateral_extension_onset = "phased") holds contacts with L > u at F = f(2u): their rows of
    the bordered system are dF/(2k) = d delta with no C or H term. A 40-grain random packing at nu = 0.49 and ~1 GPa
    has 17 of its 166 contacts phased; central differences (eps = 1e-6) of Newton-equilibrated states: measured
    4.0e-10 of max M, against 5.8e-2 with the phased rows treated as the contact form's."""
    law = coupled_law(0.49, onset="phased")
    packing = packings.random_packing(law, 40, R, 0.66, seed=1)
    contacts = packings.contacts_from_law(law, packing)
    assert int(np.sum(contacts.lateral_extension.phased_contacts)) >= 10
    reference = packings.finite_difference_moduli(law, packing, 1e-6)
    scale = np.abs(reference).max()
    error = np.abs(sm.tangent_moduli(contacts).stiffness_pa - reference).max() / scale
    unphased = replace(contacts, lateral_extension=replace(contacts.lateral_extension, phased_contacts=None))
    ignored = np.abs(sm.tangent_moduli(unphased).stiffness_pa - reference).max() / scale
    assert error < 1e-8
    assert ignored > 1e-2
