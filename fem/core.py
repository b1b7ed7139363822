"""Shared FEM pieces: the compressible neo-Hookean energy, penalty contact, and a SNES Newton solve.

Strain energy per unit reference volume (compressible neo-Hookean, e.g. Bonet & Wood 2008, Eq. 6.28):

    psi = G/2 (I1 - 3) - G ln J + lambda/2 (ln J)^2,   lambda = 2 G nu / (1 - 2 nu)

which reduces to Hooke's law (G, nu) at small strain. A rigid frictionless plate at
x_i = R - delta is enforced by the penalty energy (k/2) * integral <X_i + u_i - (R - delta)>_+^2 dA
over the sphere surface in the reference configuration, k = PENALTY_FACTOR * E / h_contact.
The plate force is the integral of k <g>_+ dA, which is the exact reaction of that energy.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

import fem  # noqa: F401  (form cache directory)
from analysis.records import environment_versions

# Penalty stiffness k = PENALTY_FACTOR * E / h_contact [Pa/m]. The penalty's penetration is
# ~ 2/(pi * PENALTY_FACTOR * N) of the approach for N elements per contact radius; at 1e4 and
# N = 5 that is 1.3e-5 of delta (checked in benchmarks/fem_convergence.py).
PENALTY_FACTOR = 1.0e4
# The penalty's kink at g = 0 is rounded over a width of this fraction of the peak penetration,
# which keeps Newton from cycling between contact sets (see smoothed_positive_part).
SMOOTHING_FRACTION = 0.1
MATERIALS = ("neo_hookean", "hencky", "cauchy_log_strain", "jaumann", "linear")
MATERIAL = "neo_hookean"  # the study's; the others are the material-model candidates (docs/fem.md)
STRESS_MATERIALS = ("hencky", "cauchy_log_strain")  # given by their first Piola stress, not by an energy
# given by a stress update from the last converged state (a rate form): solved along one load path on one mesh
RATE_MATERIALS = ("jaumann",)
FORMULATIONS = ("displacement", "mixed")
# "mixed": P2 displacements + P1 pressure (Taylor-Hood), neo-Hookean only: the volumetric-locking candidate
FORMULATION = "displacement"
HENCKY_SERIES_TERMS = 6  # odd powers Y, Y^3, ..., Y^11 of the artanh series of ln C_bar (hencky_deviatoric_strain)
VOLUME_QUADRATURE_DEGREE = 4
CONTACT_QUADRATURE_DEGREE = 6
NEWTON_RELATIVE_TOLERANCE = 1.0e-8  # residual norm / plate force scale (Hertz force at delta)
NEWTON_MAX_ITERATIONS = 60
ENERGY_LINE_SEARCH = False
POLISH_ITERATIONS = 12
LINE_SEARCH = "basic"  # PETSc SNES line search: full Newton steps (the smoothed penalty keeps them safe)


def lame_lambda(shear_pa: float, poisson: float) -> float:
    return 2.0 * shear_pa * poisson / (1.0 - 2.0 * poisson)


def neo_hookean_shear_energy(deformation_gradient, shear_pa: float):
    """G/2 (I1 - 3) - G ln J [J/m^3]: the neo-Hookean energy without its volumetric term lambda/2 (ln J)^2,
    shared by the displacement (neo_hookean_energy) and mixed (neo_hookean_mixed_energy) forms."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    first_invariant = ufl.tr(deformation_gradient.T * deformation_gradient)
    return 0.5 * shear_pa * (first_invariant - 3.0) - shear_pa * ufl.ln(ufl.det(deformation_gradient))


def neo_hookean_energy(deformation_gradient, shear_pa: float, poisson: float):
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    log_volume = ufl.ln(ufl.det(deformation_gradient))
    return (neo_hookean_shear_energy(deformation_gradient, shear_pa)
            + 0.5 * lame_lambda(shear_pa, poisson) * log_volume ** 2)


def linear_elastic_energy(deformation_gradient, shear_pa: float, poisson: float):
    """Small-strain Hooke energy G eps:eps + lambda/2 (tr eps)^2, eps = sym(F - I): the geometrically
    linear comparison model (``MATERIAL = "linear"``), not the study's default."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    lam = lame_lambda(shear_pa, poisson)
    dimension = deformation_gradient.ufl_shape[0]
    strain = ufl.sym(deformation_gradient - ufl.Identity(dimension))
    return shear_pa * ufl.inner(strain, strain) + 0.5 * lam * ufl.tr(strain) ** 2


def hencky_deviatoric_strain(deformation_gradient):
    """dev H = (1/2) ln C_bar, the deviatoric part of Hencky's strain H = (1/2) ln C, C_bar = J^(-2/3) F^T F.

    UFL has no matrix logarithm, so ln C_bar = 2 artanh(Y) = 2 sum_k Y^(2k+1)/(2k+1), Y = (C_bar - I)(C_bar + I)^-1
    (a function of C_bar: symmetric, commuting with C). The isochoric C_bar keeps the eigenvalues near 1: a principal
    stretch of 0.8 with the lateral 1.1 of nu ~ 0.5 gives |y| = 0.21, where HENCKY_SERIES_TERMS = 6 odd powers
    leave a relative error below 1e-8. The volumetric part, tr H = ln J, is exact (see hencky_stress)."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    identity = ufl.Identity(deformation_gradient.ufl_shape[0])
    jacobian = ufl.det(deformation_gradient)
    isochoric = jacobian ** (-2.0 / 3.0) * deformation_gradient.T * deformation_gradient
    ratio = (isochoric - identity) * ufl.inv(isochoric + identity)
    square = ratio * ratio
    power, series = ratio, ratio
    for term in range(1, HENCKY_SERIES_TERMS):
        power = power * square
        series = series + power / (2.0 * term + 1.0)
    return series


def hencky_stress(deformation_gradient, shear_pa: float, poisson: float):
    """T = 2G dev H + K ln J I (= 2G H + lambda tr H I), K = lambda + 2G/3 [Pa]: Hooke's law on Hencky's strain
    H = (1/2) ln C in the material frame (T = R^T tau R, tau the Kirchhoff stress of the Hencky material; the
    Cauchy stress of the Abaqus material below). It commutes with C, which the two first Piola stresses use."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    bulk = lame_lambda(shear_pa, poisson) + 2.0 * shear_pa / 3.0
    identity = ufl.Identity(deformation_gradient.ufl_shape[0])
    return (2.0 * shear_pa * hencky_deviatoric_strain(deformation_gradient)
            + bulk * ufl.ln(ufl.det(deformation_gradient)) * identity)


def hencky_first_piola(deformation_gradient, shear_pa: float, poisson: float):
    """P = F^-T T [Pa]: the Hencky hyperelastic material, psi = G H:H + lambda/2 (tr H)^2, Kirchhoff stress
    tau = 2G ln V + lambda ln J I (Bonet & Wood 2008, sec. 6.6; Xiao, Bruhns & Meyers 1997, Acta Mech. 124,
    89-105, on the log rate). P = dpsi/dF because T commutes with C: S = C^-1 T, P = F S = F^-T T.

    Why the stress and not the energy: the Jacobian is then one UFL derivative of P, which FFCx compiles in ~20 s,
    where the energy's second derivative had not compiled after 12 CPU-minutes."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    return ufl.inv(deformation_gradient).T * hencky_stress(deformation_gradient, shear_pa, poisson)


def cauchy_log_strain_first_piola(deformation_gradient, shear_pa: float, poisson: float):
    """P = J F^-T T [Pa]: Cauchy stress sigma = 2G ln V + lambda ln J I, Hooke's law between the true (Cauchy)
    stress and the logarithmic strain ln V. This is Abaqus' linear elasticity under NLGEOM: its solid elements take
    the Cauchy stress as the measure for every non-hyperelastic material and integrate the Jaumann rate with the
    rate of deformation (Abaqus Theory Manual 6.6, sec. 3.2, "Solid elements": finite-strain formulation), which
    along a path whose principal axes do not turn integrates to sigma = D : ln V. It is Hencky's law with the
    Cauchy stress in place of the Kirchhoff stress tau = J sigma; the two part at the order of ln J, most at
    nu = 0.01 and least at nu = 0.49. Not hyperelastic: its tangent is not symmetric."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    return ufl.det(deformation_gradient) * hencky_first_piola(deformation_gradient, shear_pa, poisson)


def jaumann_cauchy_stress(deformation_gradient, previous_gradient, previous_stress, shear_pa: float,
                           poisson: float):
    """sigma_n+1 = Q sigma_n Q^T + lambda tr(d) I + 2G d [Pa]: one increment of hypoelastic Hooke's law on the
    Jaumann rate of the Cauchy stress, sigma_J = D : D_rate, integrated by Hughes & Winget (1980, Int. J. Numer.
    Meth. Eng. 15, 1862-1867), the incrementally objective midpoint rule Abaqus/Standard's solid elements use for
    *Elastic under NLGEOM (Abaqus Theory Manual 6.6, secs. 1.5.3 and 3.2).

    With F_n, F_n+1 the deformation gradients of the last converged state and of this one, the increment's
    displacement gradient on the midpoint configuration is L = (F_n+1 - F_n) F_mid^-1, F_mid = (F_n + F_n+1)/2;
    d = sym L is the strain increment, w = skew L the spin increment, Q = (I - w/2)^-1 (I + w/2) the rotation it
    carries sigma_n by. Along a path whose principal axes do not turn, the sum of the d is ln V to second order in
    the step, so the result is the Cauchy-log-strain law (cauchy_log_strain_first_piola); where the axes turn (the
    contact edge) the two part, and the rate form's stress depends on the path."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    identity = ufl.Identity(deformation_gradient.ufl_shape[0])
    midpoint = 0.5 * (deformation_gradient + previous_gradient)
    increment = (deformation_gradient - previous_gradient) * ufl.inv(midpoint)
    strain, spin = ufl.sym(increment), ufl.skew(increment)
    rotation = ufl.inv(identity - 0.5 * spin) * (identity + 0.5 * spin)
    return (rotation * previous_stress * rotation.T + lame_lambda(shear_pa, poisson) * ufl.tr(strain) * identity
            + 2.0 * shear_pa * strain)


def cauchy_to_first_piola(deformation_gradient, cauchy_stress):
    """P = J sigma F^-T [Pa]: the first Piola stress of a Cauchy stress (Nanson's relation)."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    return ufl.det(deformation_gradient) * cauchy_stress * ufl.inv(deformation_gradient).T


def neo_hookean_mixed_energy(deformation_gradient, pressure, shear_pa: float, poisson: float):
    """psi(F, p) = G/2 (I1 - 3) - G ln J + p ln J - p^2/(2 lambda) [J/m^3]: the neo-Hookean material with an
    independent pressure field p (perturbed Lagrangian; stationarity in p gives p = lambda ln J and the
    displacement energy back). With P2 displacements and P1 pressures (Taylor-Hood) it does not lock as
    lambda/G -> infinity (Brezzi & Fortin 1991; Bonet & Wood 2008, sec. 8.6, the mixed two-field principle)."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    log_volume = ufl.ln(ufl.det(deformation_gradient))
    return (neo_hookean_shear_energy(deformation_gradient, shear_pa)
            + pressure * log_volume - 0.5 * pressure ** 2 / lame_lambda(shear_pa, poisson))


def strain_energy(deformation_gradient, shear_pa: float, poisson: float):
    """The energy of the hyperelastic materials given by one: MATERIAL = "neo_hookean" (default) or "linear"."""
    if MATERIAL == "linear":
        return linear_elastic_energy(deformation_gradient, shear_pa, poisson)
    if MATERIAL != "neo_hookean":
        raise ValueError(f"material {MATERIAL!r} is given by its stress (first_piola_stress), not an energy")
    return neo_hookean_energy(deformation_gradient, shear_pa, poisson)


def first_piola_stress(deformation_gradient, shear_pa: float, poisson: float):
    """P of the materials given by their stress: MATERIAL = "hencky" or "cauchy_log_strain"."""
    if MATERIAL == "hencky":
        return hencky_first_piola(deformation_gradient, shear_pa, poisson)
    if MATERIAL == "cauchy_log_strain":
        return cauchy_log_strain_first_piola(deformation_gradient, shear_pa, poisson)
    raise ValueError(f"material {MATERIAL!r} is given by its energy (strain_energy)")


def elastic_residual(displacement, test_function, deformation_gradient, weight, dx, shear_pa: float, poisson: float):
    """The grain's internal virtual work, int P : dF[v] weight dX, for the run's MATERIAL (UFL form).

    ``deformation_gradient`` is F as a UFL expression of ``displacement`` (I + grad u in 3D; with the hoop
    stretch 1 + u_r/r in the axisymmetric model), ``weight`` the measure's factor (1, or 2 pi r). The hyperelastic
    materials take the derivative of their energy; the stress materials P : dF[v], dF[v] = d/du F in direction v."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    if MATERIAL in STRESS_MATERIALS:
        variation = ufl.derivative(deformation_gradient, displacement, test_function)
        return ufl.inner(first_piola_stress(deformation_gradient, shear_pa, poisson), variation) * weight * dx
    energy = strain_energy(deformation_gradient, shear_pa, poisson) * weight * dx
    return ufl.derivative(energy, displacement, test_function)


def material_label() -> str:
    """The ``law`` label of FEM rows: fem_<material>[_mixed] (the study's: fem_neo_hookean)."""
    return f"fem_{MATERIAL}" + ("_mixed" if FORMULATION == "mixed" else "")


def positive_part(value):
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    return ufl.conditional(ufl.gt(value, 0.0), value, 0.0)


def smoothed_positive_part(value, width):
    """<g>_+ with its kink rounded over 0 < g < w: g^2/(2w) there, g - w/2 above (C1)."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    return ufl.conditional(ufl.gt(value, width), value - 0.5 * width,
                           ufl.conditional(ufl.gt(value, 0.0), value ** 2 / (2.0 * width), 0.0))


def smoothed_positive_part_slope(value, width):
    """d/dg of :func:`smoothed_positive_part`: 1 above w, g/w on 0 < g < w, 0 below."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    return ufl.conditional(ufl.gt(value, width), 1.0, ufl.conditional(ufl.gt(value, 0.0), value / width, 0.0))


def smoothed_penalty_energy(value, width):
    """Integral of :func:`smoothed_positive_part`: g^3/(6w) for 0 < g < w, (g - w/2)^2/2 + w^2/24 above."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx

    return ufl.conditional(ufl.gt(value, width), 0.5 * (value - 0.5 * width) ** 2 + width ** 2 / 24.0,
                           ufl.conditional(ufl.gt(value, 0.0), value ** 3 / (6.0 * width), 0.0))


def smoothing_width(penalty_pa_m, young_pa: float, poisson: float, radius_m: float, approach_m: float) -> float:
    """w = SMOOTHING_FRACTION * p0 / k, p0 = 2 E* sqrt(R delta) / (pi R) the Hertz peak pressure:
    a tenth of the penalty's largest penetration, so the rounding touches only the contact edge."""
    peak = 2.0 * young_pa / (1.0 - poisson ** 2) * math.sqrt(radius_m * approach_m) / (math.pi * radius_m)
    return SMOOTHING_FRACTION * peak / penalty_pa_m


@dataclass
class NewtonResult:
    iterations: int
    residual_norm: float
    converged_reason: int
    seconds: float


class NewtonSolver:
    """Newton (PETSc SNES, backtracking line search) with a MUMPS LU solve, for residual form L."""

    _count = 0

    def __init__(self, residual, jacobian, u, bcs, energy=None):
        from dolfinx import fem as dfem  # lazy: heavy and optional, fem/ imports without FEniCSx
        from dolfinx.fem import petsc as fpetsc
        from petsc4py import PETSc

        self.u = u
        self.bcs = bcs
        self.residual = dfem.form(residual)
        self.jacobian = dfem.form(jacobian)
        self.vector = fpetsc.create_vector(self.residual)
        self.matrix = fpetsc.create_matrix(self.jacobian)
        self.energy = dfem.form(energy) if energy is not None else None
        # Globalised Newton (energy line search), then a plain-Newton polish: near convergence
        # the energy changes fall below round-off and the line search would stall.
        self.snes = self._make_snes(u.function_space.mesh.comm, LINE_SEARCH, self.energy is not None)
        self.polish = self._make_snes(u.function_space.mesh.comm, "basic", False)
        self.solution = u.vector.copy()

    def _function(self, snes, x, b):
        from dolfinx.fem import petsc as fpetsc  # lazy: heavy and optional, fem/ imports without FEniCSx
        from petsc4py import PETSc

        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        x.copy(self.u.vector)
        self.u.vector.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        with b.localForm() as local:
            local.set(0.0)
        fpetsc.assemble_vector(b, self.residual)
        fpetsc.apply_lifting(b, [self.jacobian], bcs=[self.bcs], x0=[x], scale=-1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fpetsc.set_bc(b, self.bcs, x, -1.0)

    def _make_snes(self, comm, line_search: str, with_energy: bool):
        from petsc4py import PETSc  # lazy: heavy and optional, fem/ imports without FEniCSx

        NewtonSolver._count += 1
        prefix = f"fem_newton_{NewtonSolver._count}_"
        options = PETSc.Options()
        options[f"{prefix}snes_linesearch_type"] = line_search
        snes = PETSc.SNES().create(comm)
        snes.setOptionsPrefix(prefix)
        snes.setFunction(self._function, self.vector)
        snes.setJacobian(self._jacobian, self.matrix)
        if with_energy:  # line search on the total energy: the problem is a minimisation
            snes.setObjective(self._objective)
        snes.setType("newtonls")
        snes.setFromOptions()
        ksp = snes.getKSP()
        ksp.setType("preonly")
        pc = ksp.getPC()
        pc.setType("lu")
        pc.setFactorSolverType("mumps")
        return snes

    def _objective(self, snes, x):
        from dolfinx import fem as dfem  # lazy: heavy and optional, fem/ imports without FEniCSx
        from petsc4py import PETSc

        x.copy(self.u.vector)
        self.u.vector.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        return dfem.assemble_scalar(self.energy)

    def _jacobian(self, snes, x, A, P):
        from dolfinx.fem import petsc as fpetsc  # lazy: heavy and optional, fem/ imports without FEniCSx

        A.zeroEntries()
        fpetsc.assemble_matrix(A, self.jacobian, bcs=self.bcs)
        A.assemble()

    def sensitivity(self, rhs_form, out) -> None:
        """Solve J(u) w = rhs (homogeneous Dirichlet rows) at the current u into Function ``out``."""
        from dolfinx import fem as dfem  # lazy: heavy and optional, fem/ imports without FEniCSx
        from dolfinx.fem import petsc as fpetsc
        from petsc4py import PETSc

        self._jacobian(None, self.u.vector, self.matrix, self.matrix)
        rhs = fpetsc.assemble_vector(dfem.form(rhs_form))
        fpetsc.apply_lifting(rhs, [self.jacobian], bcs=[self.bcs], scale=0.0)
        rhs.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fpetsc.set_bc(rhs, self.bcs, scale=0.0)
        ksp = PETSc.KSP().create(self.u.function_space.mesh.comm)
        ksp.setOperators(self.matrix)
        ksp.setType("preonly")
        pc = ksp.getPC()
        pc.setType("lu")
        pc.setFactorSolverType("mumps")
        ksp.solve(rhs, out.vector)
        out.x.scatter_forward()

    def solve(self, force_scale_n: float, relative_tolerance: float = NEWTON_RELATIVE_TOLERANCE,
              max_iterations: int = NEWTON_MAX_ITERATIONS) -> NewtonResult:
        """Newton from the current u until ||residual|| < tol * force_scale (raises if it fails)."""
        start = time.perf_counter()
        tolerance = relative_tolerance * force_scale_n
        self.u.vector.copy(self.solution)
        self.snes.setTolerances(rtol=1e-30, atol=tolerance, stol=1e-30, max_it=max_iterations)
        self.snes.solve(None, self.solution)
        iterations = self.snes.getIterationNumber()
        reason = self.snes.getConvergedReason()
        snes = self.snes
        if reason <= 0 and iterations < max_iterations:  # line search stalled: polish with plain Newton
            self.polish.setTolerances(rtol=1e-30, atol=tolerance, stol=1e-30, max_it=POLISH_ITERATIONS)
            self.polish.solve(None, self.solution)
            iterations += self.polish.getIterationNumber()
            reason = self.polish.getConvergedReason()
            snes = self.polish
        self.solution.copy(self.u.vector)
        self.u.x.scatter_forward()
        result = NewtonResult(iterations, float(snes.getFunctionNorm()), int(reason), time.perf_counter() - start)
        if reason <= 0:
            raise RuntimeError(f"Newton did not converge (SNES reason {reason}) after {result.iterations} "
                               f"iterations, residual {result.residual_norm:.3e} N")
        return result


def solve_from_rest(solver: NewtonSolver, u, set_penalty_fraction, force_scale_n: float,
                    relative_tolerance: float, penalty_stages, stage_tolerance: float) -> NewtonResult:
    """Newton from u = 0 by penalty continuation (soft -> full stiffness): for each stage list in
    ``penalty_stages``, in order, restart from rest and solve at each fraction of the full penalty
    (``set_penalty_fraction(fraction)`` sets the penalty and its smoothing width), the intermediate
    stages only to ``stage_tolerance``. The first list whose stages all converge gives the result, its
    ``iterations`` the total over every stage solved (those of abandoned lists included). If every list
    fails, the last RuntimeError is raised."""
    iterations, failure = 0, None
    for stages in penalty_stages:
        u.x.array[:] = 0.0
        try:
            for index, fraction in enumerate(stages):
                set_penalty_fraction(fraction)
                newton = solver.solve(force_scale_n, relative_tolerance if index == len(stages) - 1
                                      else stage_tolerance)
                iterations += newton.iterations
            newton.iterations = iterations
            return newton
        except RuntimeError as error:
            failure = error
    raise failure


def assemble_scalar(form) -> float:
    from dolfinx import fem as dfem  # lazy: heavy and optional, fem/ imports without FEniCSx

    return float(dfem.assemble_scalar(dfem.form(form)))


def nearest_node(function_space, point) -> int:
    """Index of the (blocked) node of a vector P2 space nearest to ``point``."""
    coordinates = function_space.tabulate_dof_coordinates()
    point = np.asarray(point, dtype=float)
    return int(np.argmin(np.linalg.norm(coordinates[:, :point.size] - point, axis=1)))


def versions() -> dict[str, str]:
    import dolfinx  # lazy: heavy and optional, fem/ imports without FEniCSx
    import gmsh
    from petsc4py import PETSc

    info = environment_versions()
    info.update({"dolfinx": dolfinx.__version__, "gmsh": gmsh.__version__,
                 "petsc": ".".join(str(v) for v in PETSc.Sys.getVersion())})
    return info
