"""The FEM material candidates against their closed forms, on homogeneous deformations of one cube.

Hencky (fem.core.hencky_energy): psi = G H:H + lambda/2 (tr H)^2 with H = (1/2) ln C, checked against the
principal-stretch form G sum (ln l_i)^2 + lambda/2 (sum ln l_i)^2 (numpy's eigenvalues of C) to 1e-7
relative, for a stretch with a rotation (objectivity) and strains of up to 20 %, where the artanh series is
truncated; and against Hooke's energy at 1e-4 strain (its small-strain limit), where the two differ at
third order in the strain.
"""
from __future__ import annotations

import os
import sys

import numpy as np
import pytest

from fem import core

pytestmark = pytest.mark.fem

SHEAR, NU = 29.0e9, 0.49
LAMBDA = 2.0 * SHEAR * NU / (1.0 - 2.0 * NU)


@pytest.fixture(scope="module")
def energy_density(tmp_path_factory):
    """psi [J/m^3] of a material function under the homogeneous deformation x = F X of the unit cube."""
    if "dolfinx" not in sys.modules:
        os.environ["XDG_CACHE_HOME"] = str(tmp_path_factory.mktemp("fem_cache"))
    dolfinx = pytest.importorskip("dolfinx")
    import ufl
    from dolfinx import fem as dfem, mesh as dmesh
    from mpi4py import MPI

    cube = dmesh.create_unit_cube(MPI.COMM_WORLD, 1, 1, 1)
    space = dfem.VectorFunctionSpace(cube, ("Lagrange", 1))

    def density(material, gradient: np.ndarray) -> float:
        u = dfem.Function(space)
        displacement = gradient - np.eye(3)
        u.interpolate(lambda x: displacement @ x)
        deformation = ufl.Identity(3) + ufl.grad(u)
        return float(dfem.assemble_scalar(dfem.form(material(deformation, SHEAR, NU) * ufl.dx)))

    assert dolfinx is not None
    return density


def hencky_closed_form(gradient: np.ndarray) -> float:
    logs = 0.5 * np.log(np.linalg.eigvalsh(gradient.T @ gradient))
    return SHEAR * float(np.sum(logs ** 2)) + 0.5 * LAMBDA * float(np.sum(logs)) ** 2


def rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("stretches", [(0.8, 1.1, 1.05), (0.95, 0.97, 1.2), (0.999, 1.0, 1.001)])
def test_hencky_energy_matches_the_principal_stretch_form(energy_density, stretches):
    shear_part = np.array([[1.0, 0.08, 0.0], [0.0, 1.0, 0.05], [0.0, 0.0, 1.0]])
    stretch = np.diag(stretches) @ shear_part
    gradient = rotation(0.7) @ stretch
    expected = hencky_closed_form(gradient)
    assert energy_density(core.hencky_energy, gradient) == pytest.approx(expected, rel=1e-7)


def test_hencky_energy_is_hookes_at_small_strain(energy_density):
    strain = 1.0e-4
    gradient = np.eye(3) + strain * np.array([[1.0, 0.3, 0.0], [0.0, -0.5, 0.2], [0.0, 0.0, 0.4]])
    hencky = energy_density(core.hencky_energy, gradient)
    hooke = energy_density(core.linear_elastic_energy, gradient)
    assert hencky == pytest.approx(hooke, rel=10 * strain)
    assert abs(hencky / hooke - 1.0) > 1e-9  # not the same function: finite strain separates them
