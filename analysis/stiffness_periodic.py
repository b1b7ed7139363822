"""Tangent stiffness of a packing in a periodic cell from its own stiffness matrix (pure NumPy/SciPy).

The same contact physics as the six-wall kernel (:mod:`analysis.stiffness_matrix`: the blocks of
:mod:`analysis.stiffness_blocks`, the rattler rules and spin elimination of :mod:`analysis.stiffness_assembly`,
the lateral-extension bordered system of :mod:`analysis.stiffness_lateral`), with an affine strain of the cell
in place of moving walls. Conventions of YADE's periodic ``Cell``: the cell matrix H (``hSize``) has the cell
vectors as columns; a contact joins grain 1 and the image of grain 2 shifted by the integer vector s
(``interaction.cellDist``), so its branch vector is

    l = x2 + H s - x1,    n = l / |l|,    delta = R1 + R2 - |l|.

1. Strain, compression positive, symmetric (no spin): H -> (I - eps) H and every branch vector l -> l - eps l
   before relaxation. Voigt order xx, yy, zz, yz, zx, xy with engineering shears (e_4 = 2 eps_yz), so unit
   Voigt strain 4 is eps_yz = eps_zy = 1/2.
2. Non-affine relaxation: each contact's relative displacement is du = (u2 - u1) - eps l (the affine part
   -eps l is carried by the contact, not by a grain field: a periodic network has no affine grain field that
   would give it across the cell boundary), the grain rotations are non-affine only. Each contact block acting
   on (0, 0, -eps l, 0) gives the load f_eps on the grains; K u = f_eps is solved by sparse LU. K has the
   three uniform translations as exact null vectors (K T = 0 and T^T K = 0: every contact force acts on both
   grains with opposite signs) and the load is orthogonal to them (T^T f_eps = 0), so the solve PINS the
   translations of one grain (the pinned rows are then satisfied too) and PROJECTS the mean translation out
   of the solution afterwards: u has zero mean, exactly the solution of the bordered system [[K, T], [T^T, 0]]
   (whose dense T columns would fill the LU: 1.25 s instead of 0.1 s at N = 1000); the stresses do not depend
   on the translation. The eigenvalue check runs on the same pinned K, which is positive definite exactly when
   K is on the complement of T (same stability verdict; its lowest eigenvalue bounds the projected one from
   below). Further load-free floppy modes (``floppy="project"``) are bordered onto the pinned solve.
3. Stress: Love-Weber (Cauchy) stress of the cell, compression positive,

       sigma_ij = (1/V) sum_c F_i l_j,      F = f n + T the force on grain 2,   V = |det H|,

   and its rate under the strain, from dF, dl = du and dV / V = -tr eps:

       d sigma_ij = (1/V) sum_c (dF_i l_j + F_i dl_j) + sigma_ij tr(eps)                          [Pa]

   ``stiffness_pa`` is C_IJ = d sigma_I / d e_J (Voigt): the Cauchy stress rate for a symmetric strain
   increment from the prestressed state, i.e. Wallace's stress-strain ("Birch") coefficients B. It is what a
   cell-strain probe measures (YADE's cell stress is this Love-Weber stress), what finite differences of
   re-equilibrated cells give, the periodic counterpart of the wall kernel's M_ab (= C_ab, a, b < 3), and for
   hydrostatic prestress B has the major symmetry. The energy-based elastic constants (second derivative of
   the cell energy per reference volume with respect to the Green-Lagrange strain, symmetric for conservative
   contacts) differ by terms of order sigma; derived here from tau = J^-1 P F^T (tau = -sigma tension
   positive, A = dP/dF = C + I (x) S, S = tau at the reference):

       B_ijkl = C_ijkl + (1/2)(d_ik t_jl + d_il t_jk + t_ik d_jl + t_il d_jk) - t_ij d_kl,    t = -sigma

   (for sigma = p I: B = C - p (d_ik d_jl + d_il d_jk) + p d_ij d_kl; K_B = K_C + p/3, B_44 = C_44 - p).
   :func:`lagrangian_stiffness_pa` returns C. Rattlers' contacts (not in K) keep their force and branch.
4. Moduli from C: equal-strain bulk modulus K_eps = sum_{I,J<3} C_IJ / 9 (dp/d eps_v under eps = eps_v I/3,
   the Voigt average), equal-stress K_sig = 1 / sum_{I,J<3} S_IJ (S = C^-1, the Reuss average: what an
   isotropic stress servo measures), shear C_44, C_55, C_66, the deviatoric G_ab = (C_aa - C_ab - C_ba + C_bb)/4
   of the axis pairs xy, yz, zx ((C11 - C12)/2 for cubic symmetry; the wall kernel's G_ab), and the isotropic
   estimates G_V = (C11 + C22 + C33 - C12 - C23 - C13 + 3 (C44 + C55 + C66)) / 15 (Voigt) and
   G_R = 15 / (4 (S11 + S22 + S33) - 4 (S12 + S23 + S13) + 3 (S44 + S55 + S66)) (Reuss); C symmetrised first.
Units: m, N, N/m, Pa; rotation DOFs scaled by the mean radius as in the wall kernel.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from analysis import stiffness_blocks as blocks
from analysis import stiffness_lateral
from analysis.stiffness_assembly import GrainSystem, PackingContacts, assemble, check_shapes
from analysis.stiffness_lateral import LateralBorder, LateralExtension
from analysis.stiffness_matrix import DENSE_EIGEN_LIMIT, lowest_eigenpairs, mode_grains
from analysis.stiffness_response import MechanismError, solve

VOIGT_PAIRS = ((0, 0), (1, 1), (2, 2), (1, 2), (2, 0), (0, 1))  # xx yy zz yz zx xy
MAX_FLOPPY_MODES = 400


def voigt_strain_tensor(index: int) -> np.ndarray:
    """(3, 3) symmetric strain of unit Voigt strain ``index`` (engineering shear: e_4 = 1 is eps_yz = 1/2)."""
    i, j = VOIGT_PAIRS[index]
    strain = np.zeros((3, 3))
    strain[i, j] += 0.5 if i != j else 1.0
    strain[j, i] += 0.5 if i != j else 0.0
    return strain


def voigt_stress(tensor: np.ndarray) -> np.ndarray:
    """(..., 6) Voigt components xx, yy, zz, yz, zx, xy of the symmetric part of (..., 3, 3) stresses."""
    t = np.asarray(tensor, dtype=float)
    t = 0.5 * (t + np.swapaxes(t, -1, -2))
    return np.stack([t[..., i, j] for i, j in VOIGT_PAIRS], axis=-1)


@dataclass(frozen=True)
class PeriodicContacts:
    """One state of a packing in a periodic cell, as arrays (shapes in brackets; indices 0-based)."""
    centres_m: np.ndarray  # (n, 3) grain centres (wrapped or not: the shifts go with them)
    radii_m: np.ndarray  # (n,)
    pairs: np.ndarray  # (m, 2) grain 1, grain 2 (may be equal: a grain touching its own image)
    image_shifts: np.ndarray  # (m, 3) integer shift of grain 2's image, YADE's interaction.cellDist
    cell_m: np.ndarray  # (3, 3) H, columns the cell vectors (YADE's Cell.hSize)
    forces_n: np.ndarray  # (m,) normal force magnitude, compression positive
    stiffness_n_per_m: np.ndarray  # (m,) k_n = dF/d(overlap) from the law (at delta + L with lateral extension)
    tangential_stiffness_n_per_m: np.ndarray | None = None  # (m,) sticking k_t: rotations become DOFs
    shear_forces_n: np.ndarray | None = None  # (m, 3) shear force on grain 2 (frictional only)
    friction_coefficients: np.ndarray | None = None  # (m,) mu (recorded; every contact is treated as sticking)
    coulomb_limits_n: np.ndarray | None = None  # (m,) |T| at which a contact slides (default mu f)
    lateral_extension: LateralExtension | None = None  # the Poisson coupling

    def __post_init__(self) -> None:
        n, m = len(self.radii_m), len(self.pairs)
        shapes = {"centres_m": (n, 3), "pairs": (m, 2), "image_shifts": (m, 3), "cell_m": (3, 3),
                  "forces_n": (m,), "stiffness_n_per_m": (m,)}
        check_shapes(self, shapes, m)
        if np.any(np.asarray(self.forces_n) < 0):
            raise ValueError("normal forces are magnitudes, compression positive (>= 0)")
        if m and np.any(np.all(np.asarray(self.image_shifts) == 0, axis=1) & (self.pairs[:, 0] == self.pairs[:, 1])):
            raise ValueError("a contact joins a grain to itself without an image shift")
        if abs(np.linalg.det(self.cell_m)) <= 0:
            raise ValueError("the cell matrix is singular")

    @property
    def frictional(self) -> bool:
        return self.tangential_stiffness_n_per_m is not None

    @property
    def branch_vectors_m(self) -> np.ndarray:
        """(m, 3) l = x2 + H s - x1 [m]."""
        pairs = np.asarray(self.pairs, dtype=np.intp)
        return (self.centres_m[pairs[:, 1]] + np.asarray(self.image_shifts, dtype=float) @ np.asarray(self.cell_m).T
                - self.centres_m[pairs[:, 0]])

    @property
    def lengths_m(self) -> np.ndarray:
        return np.linalg.norm(self.branch_vectors_m, axis=1)

    @property
    def normals(self) -> np.ndarray:
        branch = self.branch_vectors_m
        return branch / np.linalg.norm(branch, axis=1)[:, None]

    @property
    def volume_m3(self) -> float:
        return float(abs(np.linalg.det(self.cell_m)))

    def contact_forces_n(self) -> np.ndarray:
        """(m, 3) F = f n + T on grain 2 (T projected onto the tangent plane)."""
        n = self.normals
        force = np.asarray(self.forces_n, dtype=float)[:, None] * n
        if self.shear_forces_n is not None:
            shear = np.asarray(self.shear_forces_n, dtype=float)
            force = force + shear - np.sum(shear * n, axis=1)[:, None] * n
        return force

    def as_wall_contacts(self) -> PackingContacts:
        """The same grain-grain contacts as a wall-kernel input with no wall contacts (for its assembly)."""
        empty = np.zeros(0)
        sides = np.linalg.norm(self.cell_m, axis=0)
        return PackingContacts(np.asarray(self.centres_m, float), np.asarray(self.radii_m, float),
                               np.asarray(self.pairs, dtype=np.intp), self.normals,
                               np.asarray(self.forces_n, float), np.asarray(self.stiffness_n_per_m, float),
                               self.lengths_m, np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp), empty, empty,
                               sides, self.tangential_stiffness_n_per_m, self.shear_forces_n,
                               self.friction_coefficients, self.coulomb_limits_n, self.lateral_extension)


def love_weber_stress_pa(contacts: PeriodicContacts) -> np.ndarray:
    """(3, 3) sigma_ij = (1/V) sum_c F_i l_j [Pa], compression positive, over all contacts (rattlers' too)."""
    return contacts.contact_forces_n().T @ contacts.branch_vectors_m / contacts.volume_m3


@dataclass(frozen=True)
class PeriodicModuli:
    """Result of :func:`periodic_tangent_moduli` (compression positive; Voigt xx, yy, zz, yz, zx, xy; Pa)."""
    stiffness_pa: np.ndarray  # (6, 6) C_IJ = d sigma_I / d e_J, Cauchy (Love-Weber) stress rate, relaxed
    affine_stiffness_pa: np.ndarray  # (6, 6) the same without the non-affine relaxation (u = 0)
    stress_pa: np.ndarray  # (3, 3) Love-Weber stress of the state
    stress_rate_antisymmetry: float  # max |d sigma - d sigma^T| / max |d sigma| (0 at torque balance)
    bulk_modulus_equal_strain_pa: float
    bulk_modulus_equal_stress_pa: float
    shear_moduli_pa: np.ndarray  # (3,) C44, C55, C66 (yz, zx, xy)
    deviatoric_moduli_pa: np.ndarray  # (3,) G_xy, G_yz, G_zx = (C_aa - C_ab - C_ba + C_bb) / 4
    shear_modulus_voigt_pa: float
    shear_modulus_reuss_pa: float
    smallest_eigenvalues_n_per_m: np.ndarray  # lowest eigenvalues of sym(K) with one grain's translation pinned
    stiffness_scale_n_per_m: float
    indefinite: bool
    stress_control_stable: bool  # sym(C) positive definite: stable under full stress control of the cell
    floppy_modes: int  # load-free floppy modes projected out besides the translations (floppy="project")
    mechanical: np.ndarray  # (n,) bool, non-rattlers
    spin_modes_removed: int
    removed_force_fraction: float
    displacements_m: np.ndarray  # (n, 3, 6) non-affine grain displacement per unit Voigt strain (zero mean)
    rotations_rad: np.ndarray | None  # (n, 3, 6) grain rotations per unit Voigt strain (frictional)

    @property
    def smallest_eigenvalue_n_per_m(self) -> float:
        return float(self.smallest_eigenvalues_n_per_m[0])


def lagrangian_stiffness_pa(stiffness_pa: np.ndarray, stress_pa: np.ndarray) -> np.ndarray:
    """(6, 6) energy-based elastic constants C (d^2 W / dE dE per reference volume, Green-Lagrange strain) from
    the Cauchy stress-rate coefficients B = ``stiffness_pa`` and the prestress sigma (compression positive):
    C_ijkl = B_ijkl - (1/2)(d_ik t_jl + d_il t_jk + t_ik d_jl + t_il d_jk) + t_ij d_kl, t = -sigma (module
    docstring, point 3). Voigt in and out (engineering shear strains)."""
    tau = -0.5 * (np.asarray(stress_pa, float) + np.asarray(stress_pa, float).T)
    eye = np.eye(3)
    correction = np.zeros((6, 6))
    for a, (i, j) in enumerate(VOIGT_PAIRS):
        for b, (k, l) in enumerate(VOIGT_PAIRS):
            correction[a, b] = (0.5 * (eye[i, k] * tau[j, l] + eye[i, l] * tau[j, k] + tau[i, k] * eye[j, l]
                                       + tau[i, l] * eye[j, k]) - tau[i, j] * eye[k, l])
    return np.asarray(stiffness_pa, float) - correction


def isotropic_estimates(stiffness_pa: np.ndarray) -> dict[str, float]:
    """Voigt and Reuss bulk and shear moduli [Pa] of a (symmetrised) 6 x 6 Voigt stiffness (module docstring)."""
    c = 0.5 * (np.asarray(stiffness_pa, float) + np.asarray(stiffness_pa, float).T)
    s = np.linalg.inv(c)
    d, off = np.diag(c), (c[0, 1] + c[1, 2] + c[0, 2])
    sd, soff = np.diag(s), (s[0, 1] + s[1, 2] + s[0, 2])
    return {"bulk_voigt_pa": float(c[:3, :3].sum() / 9.0), "bulk_reuss_pa": float(1.0 / s[:3, :3].sum()),
            "shear_voigt_pa": float((d[:3].sum() - off + 3.0 * d[3:].sum()) / 15.0),
            "shear_reuss_pa": float(15.0 / (4.0 * sd[:3].sum() - 4.0 * soff + 3.0 * sd[3:].sum()))}


def _contact_blocks(contacts: PeriodicContacts, system: GrainSystem, geometric: bool) -> np.ndarray:
    """(kept, 2p, 2p) blocks of the kept contacts exactly as :func:`analysis.stiffness_assembly.assemble` forms
    them (k_n left out with lateral extension, where df is an unknown of the bordered system)."""
    keep = system.kept_contacts
    pairs = np.asarray(contacts.pairs, dtype=np.intp)[keep]
    normals, lengths = contacts.normals[keep], contacts.lengths_m[keep]
    forces = np.asarray(contacts.forces_n, float)[keep]
    stiffness = np.asarray(contacts.stiffness_n_per_m, float)[keep]
    if contacts.lateral_extension is not None:
        stiffness = np.zeros_like(stiffness)
    if contacts.frictional:
        radii = np.asarray(contacts.radii_m, float)
        shear = None if contacts.shear_forces_n is None else np.asarray(contacts.shear_forces_n, float)[keep]
        return blocks.frictional_blocks(normals, forces, stiffness, lengths, radii[pairs[:, 0]], radii[pairs[:, 1]],
                                        np.asarray(contacts.tangential_stiffness_n_per_m, float)[keep], shear,
                                        geometric)
    central = blocks.central_blocks(normals, forces, stiffness, lengths, geometric=geometric)
    return np.concatenate([np.concatenate([central, -central], axis=2),
                           np.concatenate([-central, central], axis=2)], axis=1)


def _dof_scale(system: GrainSystem) -> np.ndarray:
    """Raw-to-assembled scaling of the grain DOFs (rotations as R_mean theta)."""
    count = int(system.mechanical.sum())
    if system.dofs_per_grain == 3:
        return np.ones(3 * count)
    return np.tile(np.r_[np.ones(3), np.full(3, 1.0 / system.rotation_scale_m)], count)


def _side_pairs(side_grain: np.ndarray, n_grains: int) -> tuple[np.ndarray, np.ndarray]:
    """Ordered pairs (a, b), a != b, of contact sides on the same grain (off-diagonal of A A^T, A the
    side-by-grain incidence)."""
    incidence = sp.csr_matrix((np.ones(len(side_grain)), (np.arange(len(side_grain)), side_grain)),
                              shape=(len(side_grain), n_grains))
    same = (incidence @ incidence.T).tocoo()
    distinct = same.row != same.col
    return same.row[distinct], same.col[distinct]


def _lateral_affine_rows(contacts: PeriodicContacts, system: GrainSystem, strains: np.ndarray,
                         rotation: bool) -> np.ndarray:
    """(kept, 6) -(n_j . du_j - (H du)_j) of the affine motion du = -eps l of the kept contacts: the right-hand
    side of the bordered rows of :mod:`analysis.stiffness_lateral` (before the factor k_ref). With
    dn = (I - n n) du / l = -(I - n n) eps n, (H du)_j = sum_k U_p(F_k) c_jk (n_k . P_j eps n_j + n_j . P_k eps n_k)
    over the other contacts k at the grains p of j (rattlers' contacts are not in the system)."""
    keep = system.kept_contacts
    n = contacts.normals[keep]
    pairs = np.asarray(contacts.pairs, dtype=np.intp)[keep]
    forces = np.asarray(contacts.forces_n, float)[keep]
    strained_normal = np.einsum("vij,cj->cvi", strains, n)  # (c, 6, 3) eps n
    rows = np.einsum("ci,cvi->cv", n, strained_normal)  # n . eps n = -(n . du) / l
    lengths = contacts.lengths_m[keep]
    rows = rows * lengths[:, None]  # -n . du
    if not rotation or len(n) == 0:
        return rows
    mc = len(n)
    side_grain = np.r_[pairs[:, 0], pairs[:, 1]]
    side_contact = np.r_[np.arange(mc), np.arange(mc)]
    first, second = _side_pairs(side_grain, len(contacts.radii_m))
    j, k = side_contact[first], side_contact[second]
    lateral = contacts.lateral_extension
    radii = np.asarray(contacts.radii_m, float)[side_grain[first]]
    expansion, _ = stiffness_lateral.expansion_and_slope(forces[k], radii, lateral.young_pa, lateral.poisson,
                                                         lateral.source)
    cosine = np.sum(n[j] * n[k], axis=1)

    def turned(moving, other):  # other . P_moving eps n_moving, per strain
        projected = strained_normal[moving] - np.einsum("ci,cvi->cv", n[moving], strained_normal[moving])[:, :, None] \
            * n[moving][:, None, :]
        return np.einsum("ci,cvi->cv", n[other], projected)

    if lateral.phased_contacts is not None:  # a phased contact's row has no H (stiffness_lateral.LateralExtension)
        reached = ~np.asarray(lateral.phased_contacts, dtype=bool)[keep][j]
        j, k, expansion, cosine = j[reached], k[reached], expansion[reached], cosine[reached]
    h_affine = np.zeros((mc, 6))
    np.add.at(h_affine, j, (expansion * cosine)[:, None] * (turned(j, k) + turned(k, j)))
    return rows + h_affine


def _pinned(system: GrainSystem) -> tuple[sp.csr_matrix, LateralBorder | None]:
    """The grain stiffness (K, or K_rest and its border with lateral extension) without the translation DOFs of
    the first mechanical grain (the reduced basis lists each grain's 3 translations first)."""
    matrix = (system.rest_matrix if system.border is not None else system.matrix)[3:, 3:]
    if system.border is None:
        return matrix.tocsr(), None
    border = system.border
    return matrix.tocsr(), LateralBorder(border.force_map[3:].tocsr(), border.kinematics[:, 3:].tocsr(),
                                         border.compliance, border.reference_stiffness_n_per_m,
                                         border.wall_of_contact)


def _pinned_factor(system: GrainSystem) -> spla.SuperLU | None:
    """Sparse LU of the pinned system matrix (None if exactly singular). Minimum-degree ordering on A^T + A:
    the periodic network fills less with it than with COLAMD (N = 1000 random: fill 20 vs 32, 1.1 vs 1.9 s
    frictional)."""
    try:
        return spla.splu(sp.csc_matrix(system.matrix[3:, 3:]), permc_spec="MMD_AT_PLUS_A")
    except RuntimeError:
        return None


def _pinned_eigenpairs(system: GrainSystem, count: int,
                       factor: spla.SuperLU | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lowest eigenpairs of the pinned grain stiffness (its symmetric part; the condensed K with lateral
    extension), vectors padded back to all grain DOFs with zeros at the pinned ones. ``factor``: the LU of the
    pinned K when K is symmetric, reused for ARPACK's shift-invert at 0 above DENSE_EIGEN_LIMIT DOFs."""
    matrix, border = _pinned(system)
    if matrix.shape[0] == 0:
        return np.zeros(0), np.zeros((system.dofs, 0))
    if border is None and factor is not None and matrix.shape[0] > DENSE_EIGEN_LIMIT:
        size = matrix.shape[0]
        count = max(1, min(count, size - 2))
        inverse = spla.LinearOperator((size, size), matvec=lambda v: factor.solve(np.asarray(v, float).ravel()),
                                      dtype=float)
        values, vectors = spla.eigsh(matrix, k=count, sigma=0.0, which="LM", OPinv=inverse)
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
    elif border is None:
        values, vectors = lowest_eigenpairs(matrix, count)
    else:
        values, vectors = stiffness_lateral.condensed_eigenpairs(matrix, border, count)
    return values, np.vstack([np.zeros((3, vectors.shape[1])), vectors])


def _pinned_null_space(system: GrainSystem, threshold: float) -> np.ndarray:
    """Eigenvectors of the pinned stiffness with |lambda| <= threshold (asking for more until one is above)."""
    count = 8
    while True:
        values, vectors = _pinned_eigenpairs(system, count)
        small = np.abs(values) <= threshold
        if not small[-1] or count >= min(system.dofs - 3, MAX_FLOPPY_MODES):
            return vectors[:, small]
        count *= 2


def periodic_tangent_moduli(contacts: PeriodicContacts, geometric: bool = True, minimum_contacts: int | None = None,
                            singular_tolerance: float = 1e-10, on_indefinite: str = "flag", floppy: str = "raise",
                            lateral_rotation: bool = True) -> PeriodicModuli:
    """6 x 6 tangent stiffness C = d sigma / d e of a periodic cell under affine cell strain with the grains'
    non-affine relaxation (module docstring). Contacts with f > 0 only; rattlers removed by the wall kernel's
    rules with no wall contacts (frictionless: fewer than 4 contacts; frictional: fewer than 2, or no contact
    with another grain unless 4 or more). ``geometric=False`` drops the prestress terms (comparison only);
    ``singular_tolerance`` (of the largest diagonal entry) separates floppy from stiff modes; ``on_indefinite``
    "flag"/"raise"; ``floppy`` "raise"/"project" (load-free floppy modes besides the translations projected out
    like them). Every frictional contact sticks (no Coulomb-limit branches). Raises :class:`MechanismError` for
    a floppy mode (unless projected), a loaded floppy mode, no mechanical grain or a failed solve."""
    if on_indefinite not in ("flag", "raise") or floppy not in ("raise", "project"):
        raise ValueError("on_indefinite must be 'flag' or 'raise'; floppy 'raise' or 'project'")
    wall_form = contacts.as_wall_contacts()
    system = assemble(wall_form, geometric, minimum_contacts=minimum_contacts, lateral_rotation=lateral_rotation)
    if system.dofs == 0:
        raise MechanismError("no mechanical grain is left after removing rattlers")
    per, n_mech = system.dofs_per_grain, int(system.mechanical.sum())
    coupled = system.border is not None
    matrix = system.rest_matrix if coupled else system.matrix
    # the affine load: every kept contact's block acting on (0, 0, -eps l, 0)
    keep = system.kept_contacts
    strains = np.stack([voigt_strain_tensor(v) for v in range(6)])
    branch = contacts.branch_vectors_m[keep]
    affine = -np.einsum("vij,cj->civ", strains, branch)  # (c, 3, 6) du per unit Voigt strain
    contact_blocks = _contact_blocks(contacts, system, geometric)
    affine_action = contact_blocks[:, :, per:per + 3] @ affine  # block @ q_aff, (c, 2p, 6)
    raw_load = np.zeros((per * n_mech, 6))
    np.add.at(raw_load, system.contact_dofs.ravel(), -affine_action.reshape(-1, 6))
    load = system.basis.T @ (_dof_scale(system)[:, None] * raw_load)
    if coupled:
        border = system.border
        rows = _lateral_affine_rows(contacts, system, strains, lateral_rotation)
        load = np.vstack([load, border.reference_stiffness_n_per_m * rows])
    # stability, with one grain's translations pinned (module docstring, point 2)
    scale = float(np.max(np.abs(matrix.diagonal())))
    if coupled:
        scale = max(scale, float(np.max(np.abs((border.force_map @ sp.diags(1.0 / border.compliance.diagonal())
                                                @ border.kinematics).diagonal()))))
    factor = _pinned_factor(system)
    symmetric = not coupled and abs(matrix - matrix.T).max() <= 1e-12 * scale
    values, vectors = _pinned_eigenpairs(system, 6, factor if symmetric else None)
    threshold = singular_tolerance * scale
    translations = np.linalg.qr(system.basis.T @ np.kron(np.ones((n_mech, 1)), np.eye(per)[:, :3]))[0]
    modes = None
    if np.any(np.abs(values) <= threshold):
        modes = _pinned_null_space(system, threshold)
        loading = np.linalg.norm(modes.T @ load[:system.dofs]) / max(np.linalg.norm(load), 1e-300)
        if floppy == "raise" or loading > 1e-8:
            raise MechanismError(
                f"grain stiffness matrix is singular beyond the three translations: {modes.shape[1]} floppy "
                f"mode(s) against a scale of {scale:.3g} N/m, {'load-free' if loading <= 1e-8 else 'LOADED'} "
                f"(relative load {loading:.2g}); floppy='project' solves load-free modes",
                grains=mode_grains(system, modes), relative_load=float(loading))
    indefinite = bool(np.any(values < -threshold))
    if indefinite and on_indefinite == "raise":
        raise MechanismError(f"grain stiffness matrix is indefinite (eigenvalue {values[0]:.3g} N/m)")
    # solve with grain 0's translations pinned (a bordered matrix with dense translation columns fills the LU),
    # then remove the mean translation: the same as the projected solve, since T^T K = 0 and T^T load = 0
    pinned = system.matrix[3:, 3:]
    if modes is None:
        solution = solve(pinned, load[3:], factor=factor)
    else:
        solution = solve(pinned, load[3:], modes[3:])
    solution = np.vstack([np.zeros((3, 6)), solution])
    solution[:system.dofs] -= translations @ (translations.T @ solution[:system.dofs])
    reduced = solution[:system.dofs]
    raw = _dof_scale(system)[:, None] * (system.basis @ reduced)  # raw DOFs (rad for rotations)
    local = raw[system.contact_dofs]  # (c, 2p, 6)
    total = local.copy()
    total[:, per:per + 3, :] += affine
    dforce = -(contact_blocks[:, per:per + 3, :] @ total)  # force change on grain 2, (c, 3, 6)
    affine_force = -(contact_blocks[:, per:per + 3, per:per + 3] @ affine)
    if coupled:
        # the bordered unknowns after the grain DOFs are the force increments dF / k_ref (kept contacts in order)
        n = contacts.normals[keep]
        force_rates = border.reference_stiffness_n_per_m * solution[system.dofs:]
        dforce = dforce + n[:, :, None] * force_rates[:, None, :]
        # without relaxation (q = 0): (diag(1/k) - C) dF = rows
        affine_rates = spla.splu(sp.csc_matrix(border.compliance)).solve(np.ascontiguousarray(rows))
        affine_force = affine_force + n[:, :, None] * affine_rates[:, None, :]
    drelative = local[:, per:per + 3, :] - local[:, :3, :] + affine
    stress = love_weber_stress_pa(contacts)
    volume = contacts.volume_m3
    force = contacts.contact_forces_n()[keep]
    trace = np.trace(strains, axis1=1, axis2=2)
    rate = (np.einsum("civ,cj->vij", dforce, branch) + np.einsum("ci,cjv->vij", force, drelative)) / volume \
        + trace[:, None, None] * stress[None]
    affine_rate = (np.einsum("civ,cj->vij", affine_force, branch) + np.einsum("ci,cjv->vij", force, affine)) \
        / volume + trace[:, None, None] * stress[None]
    antisymmetry = float(np.max(np.abs(rate - np.swapaxes(rate, 1, 2))) / max(np.max(np.abs(rate)), 1e-300))
    modulus, affine_modulus = voigt_stress(rate).T, voigt_stress(affine_rate).T
    estimates = isotropic_estimates(modulus)
    compliance = np.linalg.inv(modulus)
    deviatoric = np.array([(modulus[a, a] - modulus[a, b] - modulus[b, a] + modulus[b, b]) / 4.0
                           for a, b in ((0, 1), (1, 2), (2, 0))])
    per_grain = (system.basis @ reduced).reshape(-1, per, 6)
    displacements = np.zeros((len(contacts.radii_m), 3, 6))
    displacements[system.mechanical] = per_grain[:, :3, :]
    rotations = None
    if per == 6:
        rotations = np.zeros((len(contacts.radii_m), 3, 6))
        rotations[system.mechanical] = per_grain[:, 3:, :] / system.rotation_scale_m
    return PeriodicModuli(modulus, affine_modulus, stress, antisymmetry, float(modulus[:3, :3].sum() / 9.0),
                          float(1.0 / compliance[:3, :3].sum()), np.diag(modulus)[3:].copy(), deviatoric,
                          estimates["shear_voigt_pa"], estimates["shear_reuss_pa"], values, scale, indefinite,
                          bool(np.linalg.eigvalsh(0.5 * (modulus + modulus.T))[0] > 0),
                          0 if modes is None else modes.shape[1],
                          system.mechanical, system.spin_modes_removed, system.removed_force_fraction,
                          displacements, rotations)
