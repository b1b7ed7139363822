"""Tatara's lateral extension (Poisson effect) of a grain, and the overlap offsets it causes.

Radial expansion of the equator of an elastic sphere squeezed by a diametral pair of forces F
(Tatara 1991, J. Eng. Mater. Technol. 113(3) 285-291; numbered Eq. 6.1 in Constandinou's 2023 thesis,
chapter 6 = Constandinou & Hanley 2022, Géotechnique Letters 12(1) 80-84):

    U(R) = F (1 + nu) / (pi E R) * [ 1/(2 sqrt 2) - (1 - 2 nu)(1 - 1/sqrt 2) ]      [m]

U is linear in F. Coupling used in this package: at contact j of grain p the other contacts k of
that grain push its surface outward by

    L_p(j) = sum_{k != j} (1/2) U_p(F_k) sin^2(theta_jk),      theta_jk = angle between normals j, k

so a contact's effective overlap is its geometric overlap plus L_p(j) + L_q(j) (a rigid wall has no
L). Each contact carries half of its diametral pair, hence the 1/2.

* Right angles (sin^2 = 1), e.g. one grain in six walls: exact linear superposition of Tatara's
  solution for the perpendicular diametral pairs; each wall sees 4 x U/2 = 2U.
* Opposite contacts (sin^2 = 0) do not push each other out (their pair is what squeezes).
* Any other angle: the sin^2 weighting (the projection of an axisymmetric equatorial bulge onto
  the direction of contact j) is a modelling choice interpolating between those two exact cases,
  not an elasticity solution; it also ignores that U is the equatorial value only.

Units: m, Pa, N.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from analysis.contact.lateral_extension_table import extension_ratio

_SQRT2 = np.sqrt(2.0)


def expansion_coefficient(radius_m: ArrayLike, young_pa: ArrayLike, poisson: ArrayLike) -> np.ndarray:
    """u = U/F = (1+nu)/(pi E R) [1/(2 sqrt2) - (1-2nu)(1-1/sqrt2)] [m/N] (Eq. 6.1)."""
    nu = np.asarray(poisson, dtype=float)
    bracket = 1.0 / (2.0 * _SQRT2) - (1.0 - 2.0 * nu) * (1.0 - 1.0 / _SQRT2)
    return (1.0 + nu) / (np.pi * np.asarray(young_pa, dtype=float) * np.asarray(radius_m, dtype=float)) * bracket


def radial_expansion(force_n: ArrayLike, radius_m: ArrayLike, young_pa: ArrayLike, poisson: ArrayLike) -> np.ndarray:
    """U(R) [m]: outward radial displacement of the equator under a diametral pair F (Eq. 6.1)."""
    force = np.maximum(np.asarray(force_n, dtype=float), 0.0)  # np.clip costs ~25 us a call here
    return force * expansion_coefficient(radius_m, young_pa, poisson)


def fem_lateral_extension(force_n: ArrayLike, radius_m: ArrayLike, young_pa: ArrayLike,
                          poisson: ArrayLike) -> np.ndarray:
    """U(R) [m]: outward radial displacement of the equator under a diametral pair F, from this package's FEM.

    Eq. 6.1 (:func:`radial_expansion`, same signature) times the tabulated ratio U_FEM / U_Eq6.1 at
    F / (E R^2) and nu (:func:`analysis.contact.lateral_extension_table.extension_ratio`; docs/fem.md).
    """
    force = np.asarray(force_n, dtype=float)
    load = force / (np.asarray(young_pa, dtype=float) * np.asarray(radius_m, dtype=float) ** 2)
    return extension_ratio(load, poisson) * radial_expansion(force_n, radius_m, young_pa, poisson)


def _unit(normals: ArrayLike) -> np.ndarray:
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


LATERAL_EXTENSION_SOURCES = ("equation_6_1", "fem")


def expansion_function(source: str = "equation_6_1"):
    """U(F, R, E, nu) [m] of a given source: Tatara's closed form (Eq. 6.1, :func:`radial_expansion`) or
    this package's FEM (:func:`fem_lateral_extension`: Eq. 6.1 times the FEM/series ratio tabulated
    against nu and load, numpy only; see docs/fem.md)."""
    if source == "equation_6_1":
        return radial_expansion
    if source == "fem":
        return fem_lateral_extension
    raise ValueError(f"unknown lateral-extension source {source!r}; allowed: {', '.join(LATERAL_EXTENSION_SOURCES)}")


LATERAL_EXTENSION_ONSETS = ("contact", "phased")


def onset_offset(offset_m: ArrayLike, overlap_m: ArrayLike, onset: str = "contact") -> np.ndarray:
    """The share of the lateral-extension offset L [m] that the pair law sees at the geometric overlap u [m].

    ``contact``: all of it, F = f(u + L) from the first touch; a contact that closes inside a neighbour's bulge
    (L > u) then jumps from 0 to f(L) at u = 0. ``phased``: min(L, u) for u > 0, so F = f(2u) while L > u and f(u + L)
    beyond: the force is continuous at u = 0 and the same as ``contact`` once u >= L. The true bulge would touch at
    u = -L (a gap), which a contact detected at u > 0 cannot see; both forms approximate that for u < L only. Why
    the phased form: in random packings at nu = 0.49 and damping 0.2 the jump kept light grains chattering and
    stalled levels at 100-200 MPa (benchmarks/results/packing_performance_notes.md)."""
    offset = np.asarray(offset_m, dtype=float)
    if onset == "contact":
        return offset
    if onset != "phased":
        raise ValueError(f"unknown lateral-extension onset {onset!r}; allowed: {', '.join(LATERAL_EXTENSION_ONSETS)}")
    return np.minimum(offset, np.maximum(np.asarray(overlap_m, dtype=float), 0.0))


def onset_phased(offset_m: ArrayLike, overlap_m: ArrayLike, onset: str = "contact") -> np.ndarray:
    """Where the ``phased`` onset holds the law overlap at 2u (L >= u > 0): there d(u + L_seen)/du = 2 and the
    neighbours' forces do not move it (dL_seen/dL = 0); elsewhere both derivatives are 1 (:func:`onset_offset`)."""
    overlap = np.asarray(overlap_m, dtype=float)
    if onset == "contact":
        return np.zeros(overlap.shape, dtype=bool)
    return (overlap > 0) & (np.asarray(offset_m, dtype=float) >= overlap)


PHASED_OVERLAP_GAIN = 2.0  # d(u + min(L, u))/du where the phased onset holds the law overlap at 2u


def onset_overlap_gain(phased: ArrayLike) -> np.ndarray:
    """d(law overlap)/d(geometric overlap) at fixed offsets [-]: 2 on the contacts :func:`onset_phased` marks (the
    law sees 2u there), 1 elsewhere; a contact's tangent dF/du is this times the pair law's."""
    return np.where(np.asarray(phased, dtype=bool), PHASED_OVERLAP_GAIN, 1.0)


def grain_offsets(normals: ArrayLike, forces: ArrayLike, radius_m: float, young_pa: float,
                  poisson: float, source: str = "equation_6_1") -> np.ndarray:
    """L(j) = sum_{k != j} U(F_k) sin^2(theta_jk) / 2 [m] for the m contacts of one grain.

    ``normals`` (m, 3) any length and sign; ``forces`` (m,) compressive normal forces [N]
    (negative ones count as zero). For the six walls of a box with equal F: 2U(F) per wall.
    """
    n = _unit(normals)
    expansion = expansion_function(source)(np.clip(np.asarray(forces, dtype=float), 0.0, None), radius_m,
                                           young_pa, poisson)
    sin2 = 1.0 - (n @ n.T) ** 2
    np.fill_diagonal(sin2, 0.0)
    return 0.5 * sin2 @ expansion


_OUTER_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))   # xx yy zz xy xz yz of n n^T
_OUTER_WEIGHTS = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])            # off-diagonals count twice in n^T M n


class LateralCoupling:
    """The offsets L_p(j) + L_q(j) [m] of a fixed set of contacts, for any contact forces.

    Built once from the geometry (bodies, normals, radii: everything but the forces), then
    :meth:`offsets` is called for many force vectors: the law adapter iterates the coupled law
    F = F_law(u + L(F)) at one geometry. ``body1``, ``body2`` (m,) integer body ids; ``normals`` (m, 3)
    any length and sign; ``radius_by_body`` (nbodies,) [m]; ``deformable_by_body`` (nbodies,) bool (False
    for walls, whose radius is ignored); E [Pa], nu [-]; ``source`` as :func:`expansion_function`.

    O(m) per evaluation: per body the sums W_p = sum_k w_k and M_p = sum_k w_k n_k n_k^T (w_k = U_p(F_k)/2)
    give L_p(j) = W_p - n_j^T M_p n_j, since sin^2 = 1 - (n_j . n_k)^2 and the k = j term vanishes
    identically.
    """

    def __init__(self, body1: ArrayLike, body2: ArrayLike, normals: ArrayLike, radius_by_body: ArrayLike,
                 deformable_by_body: ArrayLike, young_pa: float, poisson: float, source: str = "equation_6_1"):
        body1 = np.asarray(body1, dtype=np.intp)
        body2 = np.asarray(body2, dtype=np.intp)
        if np.any(body1 == body2):
            raise ValueError("contact_offsets: a contact joins a body to itself")
        n = _unit(normals)
        outer = np.stack([n[:, i] * n[:, k] for i, k in _OUTER_PAIRS], axis=1)          # (m, 6)
        radius = np.asarray(radius_by_body, dtype=float)
        deformable = np.asarray(deformable_by_body, dtype=bool)
        self.count = body1.shape[0]
        self.nbodies = radius.shape[0]
        self.expansion = expansion_function(source)
        self.young_pa, self.poisson = young_pa, poisson
        # Both sides of every contact stacked (2m): the body, whether it is a grain, its radius (1 for a wall,
        # never used). Per body the 7 sums [W_p, M_p] come from one bincount over body * 7 + column.
        self.body = np.concatenate([body1, body2])
        self.grain = deformable[self.body]
        self.radius = np.where(self.grain, radius[self.body], 1.0)
        self.basis = np.empty((2 * self.count, 7))                                         # [1, n n^T]
        self.basis[:, 0] = 1.0
        self.basis[:self.count, 1:] = outer
        self.basis[self.count:, 1:] = outer
        self.projection = np.empty((2 * self.count, 7))                                    # W_p - n^T M_p n
        self.projection[:, 0] = 1.0
        self.projection[:self.count, 1:] = -outer * _OUTER_WEIGHTS
        self.projection[self.count:, 1:] = self.projection[:self.count, 1:]
        self.index = ((7 * self.body)[:, None] + np.arange(7)).ravel()

    def offsets(self, forces: ArrayLike) -> np.ndarray:
        """L_p(j) + L_q(j) [m] for every contact j at the compressive normal forces ``forces`` (m,) [N]
        (negative ones count as zero)."""
        force = np.maximum(np.asarray(forces, dtype=float), 0.0)
        both = np.concatenate([force, force])
        w = 0.5 * np.where(self.grain, self.expansion(both, self.radius, self.young_pa, self.poisson), 0.0)
        sums = np.bincount(self.index, weights=(w[:, None] * self.basis).ravel(),
                           minlength=7 * self.nbodies).reshape(self.nbodies, 7)
        per_side = np.einsum("ij,ij->i", sums[self.body], self.projection)
        # A contact's own term is zero by construction; round-off can leave -1e-30: clip.
        return np.maximum(per_side[:self.count] + per_side[self.count:], 0.0)

    def offset_matrix(self, rows: ArrayLike) -> sp.csr_matrix | None:
        """A (len(rows), count) [m/N] with offsets(F)[rows] = A @ max(F, 0) where U is linear in F (Eq. 6.1:
        A_jk = sum over the grains p that j and k share of u_p sin^2(theta_jk) / 2, u_p = U_p / F); None for a U that
        is not (the ``fem`` source). For evaluating a few contacts' offsets many times (the law adapter's per-step
        light-contact hook): one sparse product instead of the per-body sums over every contact."""
        if self.expansion is not radial_expansion:
            return None
        rows = np.asarray(rows, dtype=np.intp)
        sides = np.concatenate([rows, rows + self.count])  # both sides of each row: its two bodies
        row_of_side = np.tile(np.arange(len(rows)), 2)
        order = np.argsort(self.body, kind="stable")
        ordered = self.body[order]
        start = np.searchsorted(ordered, self.body[sides], side="left")
        counts = np.searchsorted(ordered, self.body[sides], side="right") - start
        counts = np.where(self.grain[sides], counts, 0)  # a wall side bulges nothing
        side = np.repeat(np.arange(len(sides)), counts)
        within = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        other = order[np.repeat(start, counts) + within]  # the sides on the same body
        contact = other % self.count
        distinct = contact != rows[row_of_side[side]]
        side, other, contact = side[distinct], other[distinct], contact[distinct]
        cosine_squared = np.sum(self.basis[sides[side], 1:] * _OUTER_WEIGHTS * self.basis[other, 1:], axis=1)
        coefficient = expansion_coefficient(self.radius[sides[side]], self.young_pa, self.poisson)
        values = 0.5 * coefficient * (1.0 - cosine_squared)
        return sp.coo_matrix((values, (row_of_side[side], contact)), shape=(len(rows), self.count)).tocsr()

    def restricted(self, contacts: ArrayLike) -> "LateralCoupling":
        """The coupling of a subset of these contacts (``contacts``: their indices, in the order the offsets come
        back), without the geometry rebuilt: the per-body sums then run over the subset's contacts only. A contact's
        offsets are exact in it when every contact of its two grains is in the subset (what the law adapter's
        light-contact hook keeps: the light contacts and every contact sharing a grain with one), so a per-step
        evaluation costs the subset's size, not the packing's."""
        chosen = np.asarray(contacts, dtype=np.intp)
        both = np.concatenate([chosen, chosen + self.count])
        subset = object.__new__(LateralCoupling)
        subset.count, subset.nbodies = chosen.shape[0], self.nbodies
        subset.expansion, subset.young_pa, subset.poisson = self.expansion, self.young_pa, self.poisson
        subset.body, subset.grain, subset.radius = self.body[both], self.grain[both], self.radius[both]
        subset.basis, subset.projection = self.basis[both], self.projection[both]
        subset.index = ((7 * subset.body)[:, None] + np.arange(7)).ravel()
        return subset


def contact_offsets(body1: ArrayLike, body2: ArrayLike, normals: ArrayLike, forces: ArrayLike,
                    radius_by_body: ArrayLike, deformable_by_body: ArrayLike, young_pa: float,
                    poisson: float, source: str = "equation_6_1") -> np.ndarray:
    """L_p(j) + L_q(j) [m] for every contact j = (p, q) of a scene, vectorised (:class:`LateralCoupling`
    built and evaluated once). ``forces`` (m,) [N]; the other arguments as :class:`LateralCoupling`'s."""
    return LateralCoupling(body1, body2, normals, radius_by_body, deformable_by_body, young_pa, poisson,
                           source).offsets(forces)


def fixed_point_error_bound(change: float, previous_change: float | None) -> float:
    """Bound on the relative error of a contraction's latest iterate, from its last two changes [-]: the stopping
    test of the coupled law's fixed point F = F_law(u + L(F)), which the law adapter iterates.

    For a contraction x -> G(x) of rate q, |G(x) - x*| <= q / (1 - q) |G(x) - x|; q is estimated by the ratio of
    the last two changes. With a single change there is no estimate: the change itself is returned (the
    plain criterion), and a ratio >= 1 (not contracting) gives inf.
    """
    if previous_change is None or previous_change <= 0.0:
        return change
    rate = change / previous_change
    return change * rate / (1.0 - rate) if rate < 1.0 else float("inf")


MAX_PROPORTIONAL_GAIN = 0.5  # k L / F above this (offsets over a third of the law overlap) is capped: at most 2 k


def proportional_loading_tangent(stiffness_n_per_m: ArrayLike, force_n: ArrayLike, offset_m: ArrayLike,
                                 max_gain: float = MAX_PROPORTIONAL_GAIN) -> np.ndarray:
    """dF/du [N/m] of a contact whose lateral-extension offset L grows in proportion to its own force.

    The pair law gives F = F_law(u + L) with tangent k = dF_law/d(overlap) [N/m]; L [m] is linear in the forces
    of the grain's other contacts (Eq. 6.1 is linear in F). When all of a grain's forces scale together, as in
    isotropic compression, dL = (L / F) dF, so dF = k (du + (L/F) dF) and

        dF/du = k / (1 - k L / F),

    exact for one grain between six walls (L = 2 U(F), every wall force equal). The gain k L / F is capped at
    ``max_gain``; a contact without force or offset keeps k. The law adapter's two-constant contact form uses it
    between law updates when a case sets numerics.lateral_extension_tangent = "proportional_loading": with k
    alone each update adds the neighbours' share of the force change, kicks that leave N = 100 packings on a
    wall-stress floor at 70-141 MPa (with it they converge; nu = 0.49 at damping 0.2 still stalls at 141 MPa).
    """
    stiffness = np.asarray(stiffness_n_per_m, dtype=float)
    force = np.asarray(force_n, dtype=float)
    loaded = force > 0
    gain = np.where(loaded, stiffness * np.asarray(offset_m, dtype=float) / np.where(loaded, force, 1.0), 0.0)
    return stiffness / (1.0 - np.clip(gain, 0.0, max_gain))
