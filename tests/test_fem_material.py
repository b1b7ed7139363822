"""The FEM material candidates against their closed forms, on homogeneous deformations of one cube.

* Hencky (fem.core.hencky_first_piola): P must be the derivative dpsi/dF of Hencky's energy
  psi = G sum (ln l_i)^2 + lambda/2 (sum ln l_i)^2 (numpy's eigenvalues of C, central differences), to 1e-7
  relative, for stretches with a shear and a rotation (objectivity) and strains of up to 20 %, where the artanh
  series of ln C_bar is truncated; and Hooke's stress at 1e-4 strain (its small-strain limit).
* The Abaqus material (fem.core.cauchy_log_strain_first_piola): its Cauchy stress P F^T / J must be
  2G ln V + lambda ln J I, ln V from numpy's eigen-decomposition of F F^T.
* The mixed neo-Hookean energy at its stationary pressure p = lambda ln J is the displacement energy, and
  below it elsewhere (it is concave in p).

Each stress is compared through one scalar, P : A with a fixed full matrix A, so that one form is compiled.
"""
from __future__ import annotations


import numpy as np
import pytest

from fem import core

pytestmark = pytest.mark.fem

SHEAR, NU = 29.0e9, 0.49
LAMBDA = 2.0 * SHEAR * NU / (1.0 - 2.0 * NU)
PROBE = np.array([[0.3, -1.1, 0.7], [0.9, 0.2, -0.4], [-0.6, 0.8, 1.3]])  # A: every component counts
SHEARED_STRETCHES = [(0.8, 1.1, 1.05), (0.95, 0.97, 1.2), (0.999, 1.0, 1.001)]


@pytest.fixture(scope="module")
def cube(fem_cache):
    """evaluate(name, expression_of_F, gradient) integrates a UFL scalar of F = gradient over the unit cube, the
    homogeneous deformation x = F X (one compiled form per name)."""
    import ufl
    from dolfinx import fem as dfem, mesh as dmesh
    from mpi4py import MPI

    mesh = dmesh.create_unit_cube(MPI.COMM_WORLD, 1, 1, 1)
    space = dfem.VectorFunctionSpace(mesh, ("Lagrange", 1))
    probe = dfem.Constant(mesh, PROBE)
    u = dfem.Function(space)
    deformation = ufl.Identity(3) + ufl.grad(u)
    forms = {}

    def evaluate(name: str, expression, gradient: np.ndarray) -> float:
        if name not in forms:
            forms[name] = dfem.form(expression(deformation, probe) * ufl.dx(metadata={"quadrature_degree": 1}))
        displacement = gradient - np.eye(3)
        u.interpolate(lambda x: displacement @ x)
        return float(dfem.assemble_scalar(forms[name]))

    return evaluate


def hencky_energy_closed_form(gradient: np.ndarray) -> float:
    logs = 0.5 * np.log(np.linalg.eigvalsh(gradient.T @ gradient))
    return SHEAR * float(np.sum(logs ** 2)) + 0.5 * LAMBDA * float(np.sum(logs)) ** 2


def energy_gradient(energy, gradient: np.ndarray, step: float = 1.0e-6) -> np.ndarray:
    """dpsi/dF by central differences [Pa]."""
    result = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            shift = np.zeros((3, 3))
            shift[i, j] = step
            result[i, j] = (energy(gradient + shift) - energy(gradient - shift)) / (2.0 * step)
    return result


def log_stretch_left(gradient: np.ndarray) -> np.ndarray:
    values, vectors = np.linalg.eigh(gradient @ gradient.T)
    return vectors @ np.diag(0.5 * np.log(values)) @ vectors.T


def rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def deformation(stretches) -> np.ndarray:
    shear_part = np.array([[1.0, 0.08, 0.0], [0.0, 1.0, 0.05], [0.0, 0.0, 1.0]])
    return rotation(0.7) @ np.diag(stretches) @ shear_part


def hencky_probe(deformation_gradient, probe):
    import ufl

    return ufl.inner(core.hencky_first_piola(deformation_gradient, SHEAR, NU), probe)


def cauchy_probe(deformation_gradient, probe):
    import ufl

    return ufl.inner(core.cauchy_log_strain_first_piola(deformation_gradient, SHEAR, NU), probe)


@pytest.mark.parametrize("stretches", SHEARED_STRETCHES)
def test_hencky_stress_is_the_derivative_of_hencky_energy(cube, stretches):
    gradient = deformation(stretches)
    expected = float(np.sum(energy_gradient(hencky_energy_closed_form, gradient) * PROBE))
    assert cube("hencky", hencky_probe, gradient) == pytest.approx(expected, rel=1e-7)


@pytest.mark.parametrize("stretches", SHEARED_STRETCHES)
def test_abaqus_material_is_hookes_law_between_cauchy_stress_and_log_strain(cube, stretches):
    gradient = deformation(stretches)
    log_strain = log_stretch_left(gradient)
    cauchy = 2.0 * SHEAR * log_strain + LAMBDA * np.trace(log_strain) * np.eye(3)
    expected_piola = np.linalg.det(gradient) * cauchy @ np.linalg.inv(gradient).T
    assert cube("cauchy", cauchy_probe, gradient) == pytest.approx(float(np.sum(expected_piola * PROBE)), rel=1e-7)
    # and it is not Hencky's law: the two part by the factor J, here 1 - J of ~1e-2
    assert abs(cube("hencky", hencky_probe, gradient) / cube("cauchy", cauchy_probe, gradient)
               - 1.0 / np.linalg.det(gradient)) < 1e-7


def test_hencky_stress_is_hookes_at_small_strain(cube):
    strain = 1.0e-4
    displacement_gradient = strain * np.array([[1.0, 0.3, 0.0], [0.0, -0.5, 0.2], [0.0, 0.0, 0.4]])
    small = 0.5 * (displacement_gradient + displacement_gradient.T)
    hooke = float(np.sum((2.0 * SHEAR * small + LAMBDA * np.trace(small) * np.eye(3)) * PROBE))
    hencky = cube("hencky", hencky_probe, np.eye(3) + displacement_gradient)
    assert hencky == pytest.approx(hooke, rel=10 * strain)
    assert abs(hencky / hooke - 1.0) > 1e-9  # finite strain separates them


@pytest.mark.parametrize("stretches", SHEARED_STRETCHES)
def test_mixed_energy_at_its_stationary_pressure_is_neo_hookean(cube, stretches):
    gradient = deformation(stretches)
    stationary = LAMBDA * np.log(np.linalg.det(gradient))

    def mixed(pressure):
        return lambda f, _: core.neo_hookean_mixed_energy(f, pressure, SHEAR, NU)

    neo_hookean = cube("neo_hookean", lambda f, _: core.neo_hookean_energy(f, SHEAR, NU), gradient)
    assert cube(f"mixed{stationary}", mixed(stationary), gradient) == pytest.approx(neo_hookean, rel=1e-10)
    off = cube(f"mixed{stationary + 1e8}", mixed(stationary + 1.0e8), gradient)
    assert off < neo_hookean  # concave in p: the stationary point is its maximum
    assert neo_hookean - off == pytest.approx(0.5 * 1.0e8 ** 2 / LAMBDA, rel=1e-7)
