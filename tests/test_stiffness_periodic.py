"""Tangent stiffness of a periodic cell (analysis.stiffness_periodic) against the bulk FCC and SC closed forms,
finite differences of Newton-equilibrated periodic states, the Lagrangian symmetry of conservative packings and
isotropy (pure Python, no YADE)."""
from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.contact.tangential import mindlin_stiffness_ratio
from analysis import lattice, single_grain
from analysis import stiffness_periodic as periodic
from analysis import stiffness_periodic_packings as packings
from analysis.contact.law import make_law
from analysis.stiffness_response import MechanismError

R = 1.0e-3
NU = 0.2
E = 2 * 29.0e9 * (1 + NU)  # G = 29 GPa, as in the other tests
MINDLIN = float(mindlin_stiffness_ratio(NU))
SQRT2 = np.sqrt(2.0)


def law_of(base="hertz", nu=NU, lateral=False, onset=None):
    table = {"base": base, "lateral_extension": lateral, **({"lateral_extension_onset": onset} if onset else {})}
    return make_law(table, 2 * 29.0e9 * (1 + nu), nu)


def fcc_closed_form(contacts):
    """Bulk FCC, every contact at f, k, d (derived in the notes; affine, each site an inversion centre):
    C44 = (sqrt2 / 2d)(k - 3f/d), (C11 - C12)/2 = (sqrt2 / 4d)(k - 7f/d); k_t adds sqrt2 k_t / 2d and 3 sqrt2 k_t / 4d
    and nothing to K."""
    f, k, d = contacts.forces_n[0], contacts.stiffness_n_per_m[0], contacts.lengths_m[0]
    return SQRT2 / (2 * d) * (k - 3 * f / d), SQRT2 / (4 * d) * (k - 7 * f / d)


@pytest.fixture(scope="module")
def random_cell():
    """150 Hertz grains (radii +-20 %) quenched at solid fraction 0.67 in a cubic periodic cell (~35 MPa)."""
    law = law_of()
    return law, packings.random_periodic_packing(law, 150, R, 0.67, seed=1)


# ------------------------------------------------------------------------------------------ FCC

@pytest.mark.parametrize("base", ["hertz", "tatara"])
@pytest.mark.parametrize("cells", [1, 2])
@pytest.mark.parametrize("overlap", [1e-4, 1e-3, 1e-2])
def test_fcc_matches_bulk_closed_forms(base, cells, overlap):
    """K (equal strain and equal stress) = lattice.fcc_bulk_tangent_modulus at the cell's stress (<= 1e-6;
    measured 2e-13); stress = lattice.fcc_bulk_state; shear closed forms (fcc_closed_form) to 1e-9; the response
    is affine (relaxation below 1e-12 of C)."""
    law = law_of(base)
    contacts = packings.periodic_contacts_from_law(law, packings.fcc_cell(law, cells, R, overlap))
    assert len(contacts.pairs) == 6 * len(contacts.radii_m)
    result = periodic.periodic_tangent_moduli(contacts)
    stress = result.stress_pa[0, 0]
    assert_allclose(result.stress_pa, stress * np.eye(3), rtol=0, atol=1e-12 * stress)
    assert stress == pytest.approx(lattice.fcc_bulk_state(law, contacts.forces_n[0], R).effective_stress_pa, rel=1e-9)
    reference = lattice.fcc_bulk_tangent_modulus(law, stress, R)
    assert result.bulk_modulus_equal_strain_pa == pytest.approx(reference, rel=1e-6)
    assert result.bulk_modulus_equal_stress_pa == pytest.approx(reference, rel=1e-6)
    shear, deviatoric = fcc_closed_form(contacts)
    assert_allclose(result.shear_moduli_pa, shear, rtol=1e-9)
    assert_allclose(result.deviatoric_moduli_pa, deviatoric, rtol=1e-9)
    assert np.max(np.abs(result.stiffness_pa - result.affine_stiffness_pa)) < 1e-12 * np.max(result.stiffness_pa)
    assert not result.indefinite and result.stress_control_stable and result.mechanical.all()


def test_fcc_finite_differences_of_equilibrated_cells():
    """Perfect 1- and 2-cell FCC (Newton finds nothing to relax) and a jittered 2-cell FCC (radii +-3e-4 R, whose
    relaxation changes C by 1.5e-3): central differences of Newton-equilibrated cells, strain 1e-6, within 1e-6
    of max |C| (measured 4e-8 and 6e-8); without the relaxation or the geometric term the kernel is off."""
    law = law_of()
    for packing in (packings.fcc_cell(law, 1, R, 1e-3), packings.fcc_cell(law, 2, R, 1e-3, 3e-4, seed=3)):
        contacts = packings.periodic_contacts_from_law(law, packing)
        result = periodic.periodic_tangent_moduli(contacts)
        differences = packings.finite_difference_stiffness(law, packing, 1e-6)
        scale = np.max(np.abs(differences))
        assert np.max(np.abs(result.stiffness_pa - differences)) < 1e-6 * scale
    assert np.max(np.abs(result.affine_stiffness_pa - differences)) > 1e-4 * scale
    no_geometry = periodic.periodic_tangent_moduli(contacts, geometric=False)
    assert np.max(np.abs(no_geometry.stiffness_pa - differences)) > 1e-4 * scale


def test_fcc_lagrangian_constants_obey_cauchy_relation():
    """Central forces with every site an inversion centre: the energy-based constants of
    lagrangian_stiffness_pa obey Cauchy's relation C12 = C44 (1e-9), while the stress-rate ones have
    C12 - C44 = 2 sigma (the prestress terms)."""
    law = law_of()
    contacts = packings.periodic_contacts_from_law(law, packings.fcc_cell(law, 1, R, 5e-3))
    result = periodic.periodic_tangent_moduli(contacts)
    stress = result.stress_pa[0, 0]
    lagrangian = periodic.lagrangian_stiffness_pa(result.stiffness_pa, result.stress_pa)
    assert lagrangian[0, 1] == pytest.approx(lagrangian[3, 3], rel=1e-9)
    assert result.stiffness_pa[0, 1] - result.stiffness_pa[3, 3] == pytest.approx(2 * stress, rel=1e-9)
    assert periodic.isotropic_estimates(lagrangian)["bulk_voigt_pa"] == pytest.approx(
        result.bulk_modulus_equal_strain_pa - stress / 3, rel=1e-9)  # K_B = K_C + p/3


@pytest.mark.parametrize("nu", [0.1, 0.3, 0.49])
@pytest.mark.parametrize("base", ["hertz", "tatara"])
@pytest.mark.parametrize("cells", [1, 2])
def test_fcc_with_lateral_extension_matches_bulk_curve(nu, base, cells):
    """Poisson-corrected law: K = lattice.fcc_bulk_curve's probe secant at probe 1e-5 (its own error ~1e-8;
    tolerance 1e-6, measured 1.4e-8); stress = fcc_bulk_state (1e-9)."""
    law = law_of(base, nu, lateral=True)
    contacts = packings.periodic_contacts_from_law(law, packings.fcc_cell(law, cells, R, 2e-3))
    result = periodic.periodic_tangent_moduli(contacts)
    stress = result.stress_pa[0, 0]
    assert stress == pytest.approx(lattice.fcc_bulk_state(law, contacts.forces_n[0], R).effective_stress_pa, rel=1e-9)
    reference = lattice.fcc_bulk_curve(law, [stress], R, 1e-5)[0]
    assert result.bulk_modulus_equal_strain_pa == pytest.approx(reference, rel=1e-6)
    assert result.bulk_modulus_equal_stress_pa == pytest.approx(reference, rel=1e-6)
    pair_law = periodic.periodic_tangent_moduli(packings.periodic_contacts_from_law(
        law_of(base, nu), packings.fcc_cell(law_of(base, nu), cells, R, 2e-3)))
    assert abs(pair_law.bulk_modulus_equal_strain_pa / reference - 1) > 1e-4  # the coupling matters


@pytest.mark.parametrize("nu", [0.1, 0.49])
def test_lateral_extension_all_six_strains_by_finite_differences(nu):
    """Coupled law, all six strains: the perfect FCC stays balanced under affine strain (inversion centres), so
    central differences of the self-consistent affine cells (strain 1e-7) are the reference: within 1e-8 of
    max |C| (measured 3.4e-10); leaving out the rotation of the normals (H) is off by 2e-6 to 9e-6."""
    law = law_of("hertz", nu, lateral=True)
    packing = packings.fcc_cell(law, 2, R, 2e-3)
    contacts = packings.periodic_contacts_from_law(law, packing)
    differences = packings.finite_difference_stiffness(law, packing, 1e-7, relax=False)
    scale = np.max(np.abs(differences))
    assert np.max(np.abs(periodic.periodic_tangent_moduli(contacts).stiffness_pa - differences)) < 1e-8 * scale
    unturned = periodic.periodic_tangent_moduli(contacts, lateral_rotation=False).stiffness_pa
    assert np.max(np.abs(unturned - differences)) > 1e-6 * scale


def test_lateral_extension_jittered_fcc_by_newton_finite_differences():
    """Coupled law, jittered 2-cell FCC (relaxation 3e-4 of C): Newton-equilibrated coupled cells, strain 1e-7,
    within 1e-8 of max |C| (measured 3.2e-10)."""
    law = law_of("hertz", 0.3, lateral=True)
    packing = packings.fcc_cell(law, 2, R, 2e-3, radius_jitter=3e-4, seed=3)
    result = periodic.periodic_tangent_moduli(packings.periodic_contacts_from_law(law, packing))
    differences = packings.finite_difference_stiffness(law, packing, 1e-7)
    scale = np.max(np.abs(differences))
    assert np.max(np.abs(result.stiffness_pa - differences)) < 1e-8 * scale
    assert np.max(np.abs(result.affine_stiffness_pa - differences)) > 1e-4 * scale


def test_sticking_friction_stiffens_fcc_in_shear_only():
    """Sticking contacts (k_t = Mindlin ratio k_n, rotations free): the affine field stays balanced (torques
    cancel over the <110> star), K unchanged (1e-9), C44 + sqrt2 k_t / 2d, (C11 - C12)/2 + 3 sqrt2 k_t / 4d (1e-9)."""
    law = law_of()
    packing = packings.fcc_cell(law, 2, R, 1e-3)
    frictionless = periodic.periodic_tangent_moduli(packings.periodic_contacts_from_law(law, packing))
    contacts = packings.periodic_contacts_from_law(law, packing, tangential_ratio=MINDLIN)
    frictional = periodic.periodic_tangent_moduli(contacts)
    k_t, d = contacts.tangential_stiffness_n_per_m[0], contacts.lengths_m[0]
    assert frictional.bulk_modulus_equal_strain_pa == pytest.approx(frictionless.bulk_modulus_equal_strain_pa,
                                                                    rel=1e-9)
    assert_allclose(frictional.shear_moduli_pa - frictionless.shear_moduli_pa, SQRT2 * k_t / (2 * d), rtol=1e-9)
    assert_allclose(frictional.deviatoric_moduli_pa - frictionless.deviatoric_moduli_pa, 3 * SQRT2 * k_t / (4 * d),
                    rtol=1e-9)
    assert np.all(frictional.shear_moduli_pa > 1.5 * frictionless.shear_moduli_pa)
    assert np.max(np.abs(frictional.rotations_rad)) < 1e-9 and not frictional.indefinite


# ------------------------------------------------------------------------------------------ simple cubic

@pytest.mark.parametrize("base", ["hertz", "tatara"])
@pytest.mark.parametrize("cells", [1, 2, 3])
@pytest.mark.parametrize("force", [0.1, 10.0])
def test_simple_cubic_matches_closed_form(base, cells, force):
    """Periodic SC chains (derived: affine, sigma = f/d^2): K = (k/d + 2 f/d^2)/3, which is also the single grain's
    tangent K at the same stress (lattice.py: delta_gg = 2 delta_w), to 1e-6; C44 = -sigma (prestress, no shear
    spring): cells >= 2 have unstable plane-sliding modes and are flagged indefinite; one grain touching its own
    images has no non-affine DOF left and is not."""
    law = law_of(base)
    contacts = packings.periodic_contacts_from_law(law, packings.simple_cubic_cell(law, force, R, cells))
    result = periodic.periodic_tangent_moduli(contacts)
    d, k = contacts.lengths_m[0], contacts.stiffness_n_per_m[0]
    stress = force / d ** 2
    assert_allclose(result.stress_pa, stress * np.eye(3), rtol=0, atol=1e-9 * stress)
    assert result.bulk_modulus_equal_strain_pa == pytest.approx((k / d + 2 * stress) / 3, rel=1e-6)
    assert result.bulk_modulus_equal_stress_pa == pytest.approx(
        single_grain.tangent_bulk_modulus(law, stress, R), rel=1e-6)
    assert_allclose(result.shear_moduli_pa, -stress, rtol=1e-6)
    assert result.indefinite == (cells >= 2)
    assert not result.stress_control_stable


def test_frictional_simple_cubic_projects_its_gear_modes():
    """Sticking SC (bipartite): 6 load-free counter-rotation modes raise by default and are projected with
    floppy='project'; sticking then gives C44 = k_t/(2d) - sigma (1e-9), K unchanged."""
    law = law_of()
    packing = packings.simple_cubic_cell(law, 1.0, R, 2)
    contacts = packings.periodic_contacts_from_law(law, packing, tangential_ratio=MINDLIN)
    with pytest.raises(MechanismError, match="load-free") as raised:
        periodic.periodic_tangent_moduli(contacts)
    # the error names the modes' grains (every grain of the 8-grain cell counter-rotates) and their load share
    assert len(raised.value.grains) == 6 and set(raised.value.grains) <= set(range(8))
    assert raised.value.relative_load < 1e-12
    result = periodic.periodic_tangent_moduli(contacts, floppy="project")
    d, k_t = contacts.lengths_m[0], contacts.tangential_stiffness_n_per_m[0]
    assert result.floppy_modes == 6
    assert_allclose(result.shear_moduli_pa, k_t / (2 * d) - 1.0 / d ** 2, rtol=1e-9)
    frictionless = periodic.periodic_tangent_moduli(packings.periodic_contacts_from_law(law, packing))
    assert result.bulk_modulus_equal_strain_pa == pytest.approx(frictionless.bulk_modulus_equal_strain_pa, rel=1e-9)


# ------------------------------------------------------------------------------------------ random packings

def test_random_cell_all_six_strains_by_finite_differences(random_cell):
    """Quenched random cell: central differences of Newton-equilibrated cells under each of the 6 strains,
    strain 1e-7, within 1e-6 of max |C| (measured 3e-9; at 1e-6 a weak contact's curvature gives 8e-5). The
    relaxation (affine K 17 % and G x5 too stiff) and the geometric term matter."""
    law, packing = random_cell
    contacts = packings.periodic_contacts_from_law(law, packing)
    result = periodic.periodic_tangent_moduli(contacts)
    differences = packings.finite_difference_stiffness(law, packing, 1e-7)
    scale = np.max(np.abs(differences))
    assert np.max(np.abs(result.stiffness_pa - differences)) < 1e-6 * scale
    assert result.affine_stiffness_pa[:3, :3].sum() / 9 > 1.1 * result.bulk_modulus_equal_strain_pa
    no_geometry = periodic.periodic_tangent_moduli(contacts, geometric=False)
    assert np.max(np.abs(no_geometry.stiffness_pa - differences)) > 1e-3 * scale
    assert result.stress_rate_antisymmetry < 1e-12 and not result.indefinite
    assert np.abs(result.displacements_m.sum(axis=0)).max() < 1e-9 * np.abs(result.displacements_m).max()


def test_random_cell_lagrangian_constants_are_symmetric(random_cell):
    """A frictionless packing is conservative: the energy-based constants (lagrangian_stiffness_pa) are symmetric
    to rounding (1e-12), while the stress-rate coefficients are not under the residual anisotropic stress
    (sigma_ij d_kl - sigma_kl d_ij; measured 2e-3 of max |C|)."""
    law, packing = random_cell
    result = periodic.periodic_tangent_moduli(packings.periodic_contacts_from_law(law, packing))
    lagrangian = periodic.lagrangian_stiffness_pa(result.stiffness_pa, result.stress_pa)
    scale = np.max(np.abs(lagrangian))
    assert np.max(np.abs(lagrangian - lagrangian.T)) < 1e-12 * scale
    assert np.max(np.abs(result.stiffness_pa - result.stiffness_pa.T)) > 1e-4 * scale


def test_random_cell_is_isotropic_within_its_sample_noise():
    """N = 300, phi = 0.67: the three axial moduli C11..C33 and the three C12..C23 each within 25 % of their mean
    (measured spreads up to 18 % over seeds 1-3); the two families of shear estimates, C44, C55, C66 and the three
    deviatoric G_ab, have equal ensemble means for an isotropic packing (a 45 degree rotation maps one onto the
    other): their means differ by less than t = 4.6 (Student, 4 degrees of freedom, 99 %) standard errors from
    the within-family scatter (measured t = 2.6 for this seed; 4.1 and 1.7 for seeds 1 and 2). The cubic FCC
    (C44 = 2 (C11 - C12)/2, no scatter) fails the same test."""
    law = law_of()
    result = periodic.periodic_tangent_moduli(packings.periodic_contacts_from_law(
        law, packings.random_periodic_packing(law, 300, R, 0.67, seed=3)))

    def shear_families_agree(result):
        shear, deviatoric = result.shear_moduli_pa, result.deviatoric_moduli_pa
        within = np.sqrt((np.var(shear, ddof=1) + np.var(deviatoric, ddof=1)) / 2)
        return abs(shear.mean() - deviatoric.mean()) <= 4.6 * within * np.sqrt(2 / 3)

    c = result.stiffness_pa
    for values in (np.diag(c)[:3], c[[0, 1, 0], [1, 2, 2]]):
        assert np.max(np.abs(values / values.mean() - 1)) < 0.25
    assert shear_families_agree(result)
    fcc = periodic.periodic_tangent_moduli(packings.periodic_contacts_from_law(law, packings.fcc_cell(law, 1, R,
                                                                                                      1e-3)))
    assert not shear_families_agree(fcc)


def test_rattler_free_state_and_translation_projection(random_cell):
    """The generator removes rattlers (every grain keeps >= 4 loaded contacts, Z > 6); the eigenvalue check of
    the pinned matrix is positive and the solution has zero mean displacement (the projected translations)."""
    law, packing = random_cell
    contacts = packings.periodic_contacts_from_law(law, packing)
    loaded = contacts.forces_n > 0
    counts = np.bincount(contacts.pairs[loaded].ravel(), minlength=len(contacts.radii_m))
    assert counts.min() >= 4 and 2 * loaded.sum() / len(counts) > 6.0
    assert np.max(np.abs(packings.grain_forces(contacts))) < 1e-9 * contacts.forces_n[loaded].mean()
    result = periodic.periodic_tangent_moduli(contacts)
    assert result.smallest_eigenvalue_n_per_m > 0 and result.mechanical.all()


def test_inputs_are_checked():
    law = law_of()
    contacts = packings.periodic_contacts_from_law(law, packings.fcc_cell(law, 1, R, 1e-3))
    with pytest.raises(ValueError, match="image_shifts"):
        periodic.PeriodicContacts(contacts.centres_m, contacts.radii_m, contacts.pairs, contacts.image_shifts[:-1],
                                  contacts.cell_m, contacts.forces_n, contacts.stiffness_n_per_m)
    with pytest.raises(ValueError, match="itself"):
        periodic.PeriodicContacts(contacts.centres_m, contacts.radii_m, np.array([[0, 0]]), np.zeros((1, 3), int),
                                  contacts.cell_m, np.ones(1), np.ones(1))
    with pytest.raises(ValueError, match="on_indefinite"):
        periodic.periodic_tangent_moduli(contacts, on_indefinite="ignore")


def test_sparse_eigen_path_matches_dense(random_cell, monkeypatch):
    """Above DENSE_EIGEN_LIMIT DOFs the pinned LU is reused for ARPACK's shift-invert at 0: forced here on the
    447-DOF cell, the lowest eigenvalues equal the dense eigh ones (1e-8 of the scale) and C is unchanged."""
    law, packing = random_cell
    contacts = packings.periodic_contacts_from_law(law, packing)
    dense = periodic.periodic_tangent_moduli(contacts)
    monkeypatch.setattr(periodic, "DENSE_EIGEN_LIMIT", 100)
    sparse = periodic.periodic_tangent_moduli(contacts)
    assert_allclose(sparse.smallest_eigenvalues_n_per_m, dense.smallest_eigenvalues_n_per_m, rtol=0,
                    atol=1e-8 * dense.stiffness_scale_n_per_m)
    assert_allclose(sparse.stiffness_pa, dense.stiffness_pa, rtol=1e-12, atol=1e-12 * np.max(dense.stiffness_pa))


def test_phased_onset_in_the_cell_by_newton_finite_differences():
    """The phased onset's rows (no C, no H, the affine H of the cell strain included) in a 40-grain random cell at
    nu = 0.49: 5 of 152 contacts phased; strain 1e-7, measured 5.6e-10 of max |C|, against 1.6e-2 with the phased
    rows treated as the contact form's."""
    law = law_of("hertz", 0.49, lateral=True, onset="phased")
    packing = packings.random_periodic_packing(law, 40, R, 0.68, seed=1)
    contacts = packings.periodic_contacts_from_law(law, packing)
    assert int(np.sum(contacts.lateral_extension.phased_contacts)) >= 3
    differences = packings.finite_difference_stiffness(law, packing, 1e-7)
    scale = np.max(np.abs(differences))
    result = periodic.periodic_tangent_moduli(contacts)
    unphased = replace(contacts, lateral_extension=replace(contacts.lateral_extension, phased_contacts=None))
    assert np.max(np.abs(result.stiffness_pa - differences)) < 1e-8 * scale
    assert np.max(np.abs(periodic.periodic_tangent_moduli(unphased).stiffness_pa - differences)) > 5e-3 * scale
