"""Tatara's lateral extension U(R) (Eq. 6.1) and the per-contact offsets built from it."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from analysis.contact import lateral_extension as lat
from analysis.contact import tatara
from analysis.single_grain import SIX_WALL_NORMALS

E = 69.6e9
NU = 0.2
R = 1.0e-3


def test_radial_expansion_closed_form_by_hand():
    # nu = 0.2: 1/(2 sqrt2) - 0.6 (1 - 1/sqrt2) = 0.353553 - 0.175736 = 0.177817; times 1.2/pi
    force = 10.0
    expected = force * 1.2 / (np.pi * E * R) * 0.1778174593052023
    assert_allclose(lat.radial_expansion(force, R, E, NU), expected, rtol=1e-14)
    # nu = 0.5: only the first term remains; nu = 0: (1/(2 sqrt2) - 1 + 1/sqrt2)/(pi E R) per N
    assert_allclose(lat.expansion_coefficient(R, E, 0.5), 1.5 / (np.pi * E * R) / (2 * np.sqrt(2)), rtol=1e-14)
    assert_allclose(lat.expansion_coefficient(R, E, 0.0), (1.5 / np.sqrt(2) - 1.0) / (np.pi * E * R), rtol=1e-14)
    assert lat.radial_expansion(-1.0, R, E, NU) == 0.0


def test_six_walls_give_two_u_per_wall():
    force = 3.7
    offsets = lat.grain_offsets(SIX_WALL_NORMALS, np.full(6, force), R, E, NU)
    assert_allclose(offsets, 2.0 * lat.radial_expansion(force, R, E, NU), rtol=1e-14)
    # a uniaxial pair does not push itself out; unequal forces superpose linearly
    pair = lat.grain_offsets(SIX_WALL_NORMALS[:2], [force, force], R, E, NU)
    assert_allclose(pair, 0.0, atol=1e-30)
    forces = np.array([1.0, 1.0, 2.0, 2.0, 5.0, 5.0])
    u = lat.radial_expansion(forces, R, E, NU)
    assert_allclose(lat.grain_offsets(SIX_WALL_NORMALS, forces, R, E, NU)[0], 0.5 * (2 * u[2] + 2 * u[4]), rtol=1e-14)
    # sin^2 weighting at 45 degrees, and normals of any length or sign
    assert_allclose(lat.grain_offsets([[2.0, 0, 0], [-1.0, -1.0, 0]], [0.0, force], R, E, NU)[0],
                    0.25 * lat.radial_expansion(force, R, E, NU), rtol=1e-13)


def _brute_force(body1, body2, normals, forces, radius, deformable):
    n = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    out = np.zeros(len(body1))
    for j in range(len(body1)):
        for p in (body1[j], body2[j]):
            if not deformable[p]:
                continue
            for k in range(len(body1)):
                if k != j and p in (body1[k], body2[k]):
                    out[j] += 0.5 * lat.radial_expansion(forces[k], radius[p], E, NU) * (1 - (n[j] @ n[k]) ** 2)
    return out


def _random_scene(rng, nbodies, ncontacts):
    body1 = rng.integers(0, nbodies, ncontacts)
    body2 = (body1 + rng.integers(1, nbodies, ncontacts)) % nbodies
    normals = rng.normal(size=(ncontacts, 3))
    forces = rng.uniform(-1.0, 10.0, ncontacts)
    radius = rng.uniform(0.5e-3, 1.5e-3, nbodies)
    deformable = np.ones(nbodies, bool)
    deformable[:6] = False           # six walls
    radius[:6] = np.nan
    return body1, body2, normals, forces, radius, deformable


def test_scene_offsets_match_brute_force():
    rng = np.random.default_rng(1)
    scene = _random_scene(rng, 20, 120)
    assert_allclose(lat.contact_offsets(*scene, E, NU), _brute_force(*scene), rtol=1e-12, atol=1e-25)


def test_scene_offsets_reduce_to_grain_offsets_for_one_grain_in_six_walls():
    forces = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    body1 = np.arange(6)                  # walls 0..5
    body2 = np.full(6, 6)                 # the grain
    radius = np.array([np.inf] * 6 + [R])
    deformable = np.array([False] * 6 + [True])
    assert_allclose(lat.contact_offsets(body1, body2, SIX_WALL_NORMALS, forces, radius, deformable, E, NU),
                    lat.grain_offsets(SIX_WALL_NORMALS, forces, R, E, NU), rtol=1e-14)


def test_scene_offsets_bounded_for_ten_thousand_contacts():
    # sin^2 <= 1: a contact's offset lies between 0 and half the sum of U over the other contacts of its two
    # bodies. (Speed is a benchmark, benchmarks/law_kernels.py, not a test.)
    rng = np.random.default_rng(2)
    body1, body2, normals, forces, radius, deformable = _random_scene(rng, 2000, 10_000)
    offsets = lat.contact_offsets(body1, body2, normals, forces, radius, deformable, E, NU)
    expansion = np.zeros(len(forces))
    grain1 = deformable[body1]
    expansion[grain1] = lat.radial_expansion(np.clip(forces[grain1], 0, None), radius[body1][grain1], E, NU)
    per_body = np.bincount(body1, weights=expansion, minlength=len(radius))
    expansion2 = np.zeros(len(forces))
    grain2 = deformable[body2]
    expansion2[grain2] = lat.radial_expansion(np.clip(forces[grain2], 0, None), radius[body2][grain2], E, NU)
    per_body += np.bincount(body2, weights=expansion2, minlength=len(radius))
    bound = 0.5 * (per_body[body1] - expansion + per_body[body2] - expansion2)
    assert (offsets >= 0).all() and (offsets <= bound * (1 + 1e-12) + 1e-30).all()
    assert offsets.max() > 0

def test_coupling_built_once_gives_every_force_vector_its_offsets():
    # the adapter builds the geometry once per update and iterates the forces: each evaluation must equal the
    # brute-force sum for those forces, and the offsets are linear in the forces (Eq. 6.1 is linear in F)
    rng = np.random.default_rng(4)
    body1, body2, normals, forces, radius, deformable = _random_scene(rng, 30, 150)
    coupling = lat.LateralCoupling(body1, body2, normals, radius, deformable, E, NU)
    for scale in (0.5, 1.0, 7.0):
        assert_allclose(coupling.offsets(scale * forces),
                        _brute_force(body1, body2, normals, scale * forces, radius, deformable), rtol=1e-12, atol=1e-25)
    positive = np.clip(forces, 0.0, None)
    assert_allclose(coupling.offsets(3.0 * positive), 3.0 * coupling.offsets(positive), rtol=1e-12, atol=1e-25)


def test_fixed_point_error_bound_brackets_the_true_error_of_a_contraction():
    # x -> q x + b contracts at rate q to b / (1 - q); after each step the bound must not be below the true
    # error of the new iterate, and for this exactly geometric sequence it equals it
    for rate in (0.005, 0.04, 0.5):
        fixed, x, previous = 2.0 / (1 - rate), 0.0, None
        for _ in range(6):
            new = rate * x + 2.0
            change = abs(new - x)
            bound = lat.fixed_point_error_bound(change, previous)
            assert bound >= abs(new - fixed) - 1e-14
            if previous is not None:
                assert_allclose(bound, abs(new - fixed), rtol=1e-6, atol=1e-13)
            x, previous = new, change
    assert lat.fixed_point_error_bound(1e-3, None) == 1e-3
    assert lat.fixed_point_error_bound(2e-3, 1e-3) == float("inf")


def test_proportional_loading_tangent_is_the_single_grain_coupled_stiffness():
    # one grain in six walls, equal wall forces: F = F_Tatara(u + 2 U(F)) exactly; dF/du by central differences
    # of that fixed point must equal k / (1 - k L / F) with k the pair tangent at u + L and L = 2 U(F)
    def wall_force(u):
        return brentq(lambda f: tatara.normal_force(u + 2 * lat.radial_expansion(f, R, E, NU), R, E, NU) - f,
                      0.0, 1e6, xtol=1e-14, rtol=1e-15)

    for strain in (1e-4, 1e-3, 1e-2):
        u = strain * R
        force = wall_force(u)
        offset = 2 * lat.radial_expansion(force, R, E, NU)
        k = tatara.normal_stiffness(u + offset, R, E, NU)
        h = 1e-4 * u
        coupled = (wall_force(u + h) - wall_force(u - h)) / (2 * h)
        assert_allclose(lat.proportional_loading_tangent(k, force, offset), coupled, rtol=1e-6)
        assert coupled > k * (1 + 1e-4)            # the coupling stiffens: the plain tangent is too soft
    # no force or no offset: the pair tangent; a huge gain is capped at 2 k
    assert_allclose(lat.proportional_loading_tangent([5.0, 5.0, 5.0], [0.0, 1.0, 1.0], [1.0, 0.0, 10.0]),
                    [5.0, 5.0, 10.0])


def test_restricted_coupling_is_exact_where_it_holds_every_contact_of_both_grains():
    # the light-contact hook evaluates the offsets over a subset: the light contacts and every contact sharing a
    # grain with one. Those light contacts' offsets must equal the whole scene's; a contact whose grain lost a
    # neighbour to the subset must not (the test would pass with a coupling that ignores the subset otherwise)
    rng = np.random.default_rng(7)
    body1, body2, normals, forces, radius, deformable = _random_scene(rng, 40, 200)
    coupling = lat.LateralCoupling(body1, body2, normals, radius, deformable, E, NU)
    light = np.array([3, 17, 58, 120])
    bodies = np.zeros(len(radius), dtype=bool)
    bodies[body1[light]] = bodies[body2[light]] = True
    support = np.flatnonzero(bodies[body1] | bodies[body2])
    subset = coupling.restricted(support)
    position = np.searchsorted(support, light)
    assert_allclose(subset.offsets(forces[support])[position], coupling.offsets(forces)[light], rtol=1e-12, atol=1e-25)
    partial = np.setdiff1d(support, np.setdiff1d(support, light)[:1])  # a neighbour of a light one left out
    assert not np.allclose(coupling.restricted(partial).offsets(forces[partial])[np.searchsorted(partial, light)],
                           coupling.offsets(forces)[light], rtol=1e-6, atol=0)


def test_phased_onset_is_continuous_at_first_touch_and_exact_once_the_overlap_passes_the_offset():
    # contact: a contact closing inside a neighbour's bulge jumps from f(0) to f(L); phased: the law overlap
    # u + min(L, u) -> 0 as u -> 0, is 2u (gain 2, the neighbours' forces do not move it) while L > u, and is the
    # contact form's u + L from u = L on
    offset = np.full(5, 2e-7)
    overlap = np.array([1e-12, 1e-7, 2e-7, 3e-7, -1e-7])
    contact = overlap + lat.onset_offset(offset, overlap, "contact")
    phased = overlap + lat.onset_offset(offset, overlap, "phased")
    assert contact[0] > 0.99 * offset[0] and phased[0] < 1e-11
    assert_allclose(phased[:3], 2 * overlap[:3], rtol=1e-15)
    assert phased[3] == contact[3]
    assert phased[4] == overlap[4]  # an open pair gets no offset (the law adapter loads no such contact)
    assert lat.onset_phased(offset, overlap, "phased").tolist() == [True, True, True, False, False]
    assert not lat.onset_phased(offset, overlap, "contact").any()
    with pytest.raises(ValueError, match="onset"):
        lat.onset_offset(offset, overlap, "gap")


def test_offset_matrix_gives_the_offsets_of_chosen_contacts_for_any_forces():
    # Eq. 6.1 is linear in F: the hook's sparse rows must reproduce the per-body sums for every force vector, on a
    # scene with walls (non-deformable bodies); the FEM source's U is not linear and has no matrix
    rng = np.random.default_rng(11)
    body1, body2, normals, forces, radius, deformable = _random_scene(rng, 30, 150)
    coupling = lat.LateralCoupling(body1, body2, normals, radius, deformable, E, NU)
    rows = np.array([0, 5, 77, 149])
    matrix = coupling.offset_matrix(rows)
    assert matrix.shape == (4, 150)
    for scale in (0.3, 1.0, 4.0):
        assert_allclose(matrix @ np.clip(scale * forces, 0, None), coupling.offsets(scale * forces)[rows], rtol=1e-12,
                        atol=1e-25)
    assert lat.LateralCoupling(body1, body2, normals, radius, deformable, E, NU, "fem").offset_matrix(rows) is None


def test_onset_overlap_gain_is_the_derivative_of_the_law_overlap():
    """d(u + L_seen)/du by central differences, away from the kink at u = L: 2 while L > u (phased), 1 beyond."""
    offset = np.full(4, 1e-6)
    overlap = np.array([2e-7, 8e-7, 1.3e-6, 4e-6])
    h = 1e-10
    law = lambda u: u + lat.onset_offset(offset, u, "phased")
    numeric = (law(overlap + h) - law(overlap - h)) / (2 * h)
    assert_allclose(lat.onset_overlap_gain(lat.onset_phased(offset, overlap, "phased")), numeric, rtol=1e-6)
    np.testing.assert_array_equal(lat.onset_overlap_gain(lat.onset_phased(offset, overlap, "contact")), 1.0)
