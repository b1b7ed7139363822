"""Exact linearisation of the lateral-extension (Poisson-corrected) contact law for the stiffness kernel, as a
sparse bordered system with the contact-force increments as extra unknowns (pure NumPy/SciPy).

The Poisson-corrected law (:class:`analysis.contact.law.ContactLaw` with ``lateral_extension``) evaluates each
contact's pair law at its geometric overlap plus the bulge of both grains (walls are rigid):

    F_j = F_law(delta_j + L_j),   L_j = sum_p sum_{k at p, k != j} (1/2) U_p(F_k) sin^2(theta_jk)

(:mod:`analysis.contact.lateral_extension`; p runs over the grains of contact j, U_p the equator displacement
of grain p under a diametral pair, Tatara's Eq. 6.1 or the FEM-corrected U of the ``fem`` source). Its
exact first variation, with k_j = dF_law/d(overlap) at the law overlap delta_j + L_j, is

    dF_j / k_j - sum_k C_jk dF_k = d delta_j + (H q)_j
    C_jk = (1/2) U_p'(F_k) sin^2(theta_jk)
    (H q)_j = sum_k (1/2) U_p(F_k) d sin^2(theta_jk) = -sum_k U_p(F_k) c_jk (n_k . dn_j + n_j . dn_k)

with c_jk = n_j . n_k and dn = (I - n n^T)(du_2 - du_1)/l for a grain-grain contact (0 at a wall): the
neighbours' force changes AND the rotation of the normals change the bulge a contact sees. Eliminating dF
would need (diag(1/k) - C)^-1, which couples every contact of a connected network (a dense inverse), so the
increments stay unknowns: with q the grain DOFs, d delta = s - D q (s the inward wall travel, D q = n . du),
d(force on grains) = G dF - K_rest q (G the force directions: +n on grain 2, -n on grain 1, n_w at a wall;
K_rest every contact term but the k_n ones: geometric, tangential), the increment solves

    [ K_rest            -k_ref G                ] [ q   ]   [ 0         ]
    [ k_ref (D - H)     k_ref^2 (diag(1/k) - C) ] [ phi ] = [ k_ref s   ],    dF = k_ref phi

(phi in m and the second block row multiplied by k_ref, the mean contact stiffness, so that every entry is of
the order of a stiffness and the LU pivots evenly). With C = H = 0 the Schur complement is the pair-law
K = K_rest + G diag(k) D. A sliding contact (:mod:`analysis.stiffness_sliding`) adds mu t on grain 2, -mu t on
grain 1 and the torques -a_i n x (mu t) to its column of G: t . dT = mu dF with the coupled dF.

Rattlers' contacts are dropped from the relaxation with their forces held: they keep their share of the
offsets but neither their force nor their normal varies. Units: m, N, N/m, Pa.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from analysis.contact.lateral_extension import (expansion_coefficient, expansion_function, onset_offset,
                                                onset_overlap_gain, onset_phased)
from analysis.contact.lateral_extension_table import extension_ratio, load_table

DENSE_EIGEN_LIMIT = 1500  # grain DOFs up to which the condensed matrix is formed densely for its eigenvalues


@dataclass(frozen=True)
class LateralExtension:
    """The lateral-extension coupling of a packing's contacts: E [Pa], nu [-], U's source (as
    :func:`analysis.contact.lateral_extension.expansion_function`) and the contacts that the phased onset holds at
    F = f(2u) (:func:`analysis.contact.lateral_extension.onset_phased`; grain pairs then walls, in the order of the
    kernel's contacts; None: none). A phased contact's row of the bordered system is dF_j / (2 k_j) = d delta_j: its
    neighbours' forces and the turning normals do not reach it (no C or H row), while its own force still bulges
    its grains for the others."""
    young_pa: float
    poisson: float
    source: str = "equation_6_1"
    phased_contacts: np.ndarray | None = field(default=None, compare=False)


def law_lateral_extension(young_pa: float, poisson: float, source: str, onset: str, overlap_m: np.ndarray,
                          offsets_m: np.ndarray) -> tuple[LateralExtension, np.ndarray]:
    """(the :class:`LateralExtension` of a state, its law overlaps u + L_seen [m], 0 where u <= 0) from the
    geometric overlaps u and the offsets L of the same contacts (grain pairs then walls), ``onset`` as
    :func:`analysis.contact.lateral_extension.onset_offset`: the one place the kernels' inputs apply the onset."""
    overlap = np.asarray(overlap_m, dtype=float)
    offsets = np.asarray(offsets_m, dtype=float)
    law_overlap = np.where(overlap > 0, overlap + onset_offset(offsets, overlap, onset), 0.0)
    phased = onset_phased(offsets, overlap, onset)
    return LateralExtension(young_pa, poisson, source, phased if phased.any() else None), law_overlap


@dataclass(frozen=True)
class LateralBorder:
    """The border of the bordered system over the kept contacts (grain-grain first, then walls), in the
    same (reduced, scaled) grain DOFs as the K_rest block it borders."""
    force_map: sp.csr_matrix  # G (dofs, m_all): d(force on grains) = G dF - K_rest q
    kinematics: sp.csr_matrix  # D - H (m_all, dofs)
    compliance: sp.csc_matrix  # diag(1/k) - C (m_all, m_all) [m/N]
    reference_stiffness_n_per_m: float  # k_ref
    wall_of_contact: np.ndarray  # (m_all,) wall index 0..5, -1 for a grain-grain contact


def expansion_and_slope(force_n: np.ndarray, radius_m: np.ndarray, young_pa: float, poisson: float,
                        source: str = "equation_6_1") -> tuple[np.ndarray, np.ndarray]:
    """(U(F) [m], dU/dF [m/N]) of a grain of radius R. Eq. 6.1 is linear, U = u F with u =
    :func:`expansion_coefficient`; the ``fem`` source is U = u F rho(x, nu), rho the tabulated ratio, piecewise
    linear in x = (F/(E R^2))^(2/3), so dU/dF = u (rho + (2/3) x d rho/dx) with the slope of rho's segment
    (the right-hand one on a node; 0 beyond the last node, where the table is clamped)."""
    force = np.clip(np.asarray(force_n, dtype=float), 0.0, None)
    radius = np.asarray(radius_m, dtype=float)
    expansion = expansion_function(source)(force, radius, young_pa, poisson)
    coefficient = expansion_coefficient(radius, young_pa, poisson)
    if source == "equation_6_1":
        return expansion, np.broadcast_to(coefficient, force.shape).astype(float)
    load = force / (young_pa * radius ** 2)
    x = load ** (2.0 / 3.0)
    ratio = extension_ratio(load, poisson)
    table = load_table()
    nus = np.array(list(table))
    nu = float(np.clip(poisson, nus[0], nus[-1]))
    index = int(np.clip(np.searchsorted(nus, nu, side="right") - 1, 0, len(nus) - 2))
    weight = (nu - nus[index]) / (nus[index + 1] - nus[index])
    slope = (1.0 - weight) * _segment_slope(x, *table[nus[index]]) + weight * _segment_slope(x, *table[nus[index + 1]])
    return expansion, coefficient * (ratio + 2.0 / 3.0 * x * slope)


def _segment_slope(x: np.ndarray, nodes: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Slope of numpy's piecewise-linear interpolant through (nodes, values) at x (0 outside the nodes)."""
    segment = np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, len(nodes) - 2)
    slope = (values[segment + 1] - values[segment]) / (nodes[segment + 1] - nodes[segment])
    return np.where((x < nodes[0]) | (x >= nodes[-1]), 0.0, slope)


def border_terms(lateral: LateralExtension, grain_pairs: np.ndarray, normals: np.ndarray, lengths_m: np.ndarray,
                 forces_n: np.ndarray, stiffness_n_per_m: np.ndarray, wall_grains: np.ndarray,
                 wall_index: np.ndarray, wall_normals: np.ndarray, wall_forces_n: np.ndarray,
                 wall_stiffness_n_per_m: np.ndarray, radii_m: np.ndarray, dofs_per_grain: int,
                 rotation: bool = True, slip_directions: np.ndarray | None = None,
                 friction_coefficients: np.ndarray | None = None,
                 arms_m: tuple[np.ndarray, np.ndarray] | None = None,
                 phased: np.ndarray | None = None) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csc_matrix, float,
                                                            np.ndarray]:
    """(G, D - H, diag(1/k) - C, k_ref, wall of each contact) over the full (raw) DOFs of the mechanical grains.

    ``grain_pairs`` (mc, 2) and ``wall_grains`` (mw,) index the mechanical grains (0..n_mech-1), ``radii_m``
    theirs; all contacts given are kept ones (f > 0). ``rotation`` False drops H (for comparison only).
    ``slip_directions`` (mc, 3) unit t of the sliding contacts (zero rows stick), ``friction_coefficients``
    (mc,) their mu, ``arms_m`` their (a1, a2): with 6 DOFs a grain the sliding columns of G get mu t and the
    torques -a_i n x (mu t). ``phased`` (m_all,) bool: the kept contacts the phased onset holds at f(2u)
    (:class:`LateralExtension`): compliance 1 / (2 k) and no C or H row."""
    per = dofs_per_grain
    pairs = np.asarray(grain_pairs, dtype=np.intp).reshape(-1, 2)
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    mc, mw = len(pairs), len(wall_grains)
    m_all = mc + mw
    n_mech = len(radii_m)
    size = per * n_mech
    force = np.r_[np.asarray(forces_n, dtype=float), np.asarray(wall_forces_n, dtype=float)]
    stiffness = np.r_[np.asarray(stiffness_n_per_m, dtype=float), np.asarray(wall_stiffness_n_per_m, dtype=float)]
    if np.any(stiffness <= 0):
        raise ValueError("a loaded contact has no normal stiffness: the coupled law needs k > 0")
    wall_grains = np.asarray(wall_grains, dtype=np.intp)
    n_w = np.asarray(wall_normals, dtype=float).reshape(-1, 3)
    xyz = np.arange(3)
    # G and D: normal force directions
    rows = np.concatenate([(per * pairs[:, 1, None] + xyz).ravel(), (per * pairs[:, 0, None] + xyz).ravel(),
                           (per * wall_grains[:, None] + xyz).ravel()])
    cols = np.concatenate([np.repeat(np.arange(mc), 3), np.repeat(np.arange(mc), 3), np.repeat(mc + np.arange(mw), 3)])
    vals = np.concatenate([n.ravel(), -n.ravel(), n_w.ravel()])
    direction = sp.coo_matrix((vals, (rows, cols)), shape=(size, m_all)).tocsr()
    force_map = direction
    if slip_directions is not None and per == 6:
        t = np.asarray(slip_directions, dtype=float).reshape(-1, 3)
        mu_t = np.asarray(friction_coefficients, dtype=float)[:, None] * t
        lever = np.cross(n, mu_t)
        a1, a2 = arms_m
        rows = np.concatenate([(per * pairs[:, 1, None] + xyz).ravel(), (per * pairs[:, 0, None] + xyz).ravel(),
                               (per * pairs[:, 0, None] + 3 + xyz).ravel(), (per * pairs[:, 1, None] + 3 + xyz).ravel()])
        cols = np.tile(np.repeat(np.arange(mc), 3), 4)
        vals = np.concatenate([mu_t.ravel(), -mu_t.ravel(), (-a1[:, None] * lever).ravel(),
                               (-a2[:, None] * lever).ravel()])
        force_map = force_map + sp.coo_matrix((vals, (rows, cols)), shape=(size, m_all)).tocsr()
    # sides: (grain, contact, normal) for both grains of a pair and the grain of a wall contact
    side_grain = np.concatenate([pairs[:, 0], pairs[:, 1], wall_grains])
    side_contact = np.concatenate([np.arange(mc), np.arange(mc), mc + np.arange(mw)])
    side_normal = np.concatenate([n, n, n_w])
    first, second = _same_grain_side_pairs(side_grain, n_mech)
    gain = np.ones(m_all)
    if phased is not None:  # rows j of phased contacts carry neither C nor H (class LateralExtension)
        gain = onset_overlap_gain(phased)
        reached = gain[side_contact[first]] == 1.0
        first, second = first[reached], second[reached]
    j, k = side_contact[first], side_contact[second]
    grain = side_grain[first]
    cosine = np.sum(side_normal[first] * side_normal[second], axis=1)
    sin2 = 1.0 - cosine ** 2
    expansion, slope = expansion_and_slope(force[k], np.asarray(radii_m, dtype=float)[grain], lateral.young_pa,
                                           lateral.poisson, lateral.source)
    coupling = sp.coo_matrix((0.5 * slope * sin2, (j, k)), shape=(m_all, m_all))
    compliance = (sp.diags(1.0 / (gain * stiffness)) - coupling).tocsc()
    kinematics = direction.T.tocsr()
    if rotation:
        h_rows, h_cols, h_vals = [], [], []
        lengths = np.asarray(lengths_m, dtype=float)
        coefficient = -expansion * cosine  # -U_p(F_k) c_jk
        # n_k . dn_j acts on j's grains, n_j . dn_k on k's; both enter row j (walls do not turn)
        for moving, fixed in ((j, second), (k, first)):
            turns = moving < mc
            c = moving[turns]
            other = side_normal[fixed[turns]]
            vector = (other - np.sum(other * n[c], axis=1)[:, None] * n[c]) / lengths[c][:, None]
            vector = coefficient[turns][:, None] * vector
            for side, sign in ((1, 1.0), (0, -1.0)):
                h_rows.append(np.repeat(j[turns], 3))
                h_cols.append((per * pairs[c, side][:, None] + xyz).ravel())
                h_vals.append((sign * vector).ravel())
        if h_rows:
            rotation_term = sp.coo_matrix((np.concatenate(h_vals), (np.concatenate(h_rows), np.concatenate(h_cols))),
                                          shape=(m_all, size)).tocsr()
            kinematics = (kinematics - rotation_term).tocsr()
    wall_of = np.r_[np.full(mc, -1, dtype=np.intp), np.asarray(wall_index, dtype=np.intp)]
    return force_map, kinematics, compliance, float(np.mean(stiffness)), wall_of


def _same_grain_side_pairs(side_grain: np.ndarray, n_grains: int) -> tuple[np.ndarray, np.ndarray]:
    """All ordered pairs (a, b), a != b, of sides on the same grain (sum over grains of count^2 - count)."""
    order = np.argsort(side_grain, kind="stable")
    grains = side_grain[order]
    counts = np.bincount(grains, minlength=n_grains)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    repeat = counts[grains]
    first = np.repeat(np.arange(len(order)), repeat)
    within = np.arange(len(first)) - np.repeat(np.cumsum(repeat) - repeat, repeat)
    second = starts[grains[first]] + within
    distinct = first != second
    return order[first[distinct]], order[second[distinct]]


def bordered_matrix(rest: sp.spmatrix, border: LateralBorder, shift: float = 0.0) -> sp.csc_matrix:
    """[[K_rest - shift I, -k_ref G], [k_ref (D - H), k_ref^2 (diag(1/k) - C)]] (module docstring)."""
    scale = border.reference_stiffness_n_per_m
    top_left = rest if shift == 0.0 else rest - shift * sp.identity(rest.shape[0])
    return sp.bmat([[top_left, -scale * border.force_map], [scale * border.kinematics, scale ** 2 * border.compliance]],
                   format="csc")


def condensed_eigenpairs(rest: sp.spmatrix, border: LateralBorder, count: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Lowest eigenvalues [N/m] and vectors of the condensed stiffness K = K_rest + G (diag(1/k) - C)^-1 (D - H).

    Up to DENSE_EIGEN_LIMIT grain DOFs K is formed densely (one sparse LU of the compliance, solved for the
    columns of D - H) and the eigenvalues are those of its symmetric part, as for a pair law. Above, ARPACK's
    shift-invert runs on K itself (its inverse applied by the LU of the bordered matrix shifted by sigma =
    -1e-7 x max diagonal of K_rest): K is not symmetric when U is non-linear or the normals rotate, so these
    are the real parts of its eigenvalues nearest zero, not those of sym(K)."""
    size = rest.shape[0]
    compliance = spla.splu(border.compliance)
    if size <= DENSE_EIGEN_LIMIT:
        condensed = rest.toarray() + border.force_map @ compliance.solve(border.kinematics.toarray())
        count = max(1, min(count, size))
        return scipy.linalg.eigh((condensed + condensed.T) / 2.0, subset_by_index=[0, count - 1])
    count = max(1, min(count, size - 2))
    shift = -1e-7 * float(np.max(np.abs(rest.diagonal())))
    shifted = spla.splu(bordered_matrix(rest, border, shift))
    extra = border.compliance.shape[0]

    def inverse(vector):
        return shifted.solve(np.r_[np.asarray(vector, dtype=float).ravel(), np.zeros(extra)])[:size]

    def product(vector):
        vector = np.asarray(vector, dtype=float).ravel()
        return rest @ vector + border.force_map @ compliance.solve(border.kinematics @ vector)

    operator = spla.LinearOperator((size, size), matvec=product, dtype=float)
    inverse_operator = spla.LinearOperator((size, size), matvec=inverse, dtype=float)
    values, vectors = spla.eigs(operator, k=count, sigma=shift, OPinv=inverse_operator, which="LM")
    order = np.argsort(values.real)
    return values.real[order], vectors.real[:, order]
