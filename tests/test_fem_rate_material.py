"""The rate (hypoelastic) material, Abaqus' *Elastic under NLGEOM (fem.core.jaumann_cauchy_stress), and the state
it keeps between increments (fem.rate_history.RateHistory), on homogeneous deformations of one cube:

* a rigid rotation increment carries the stress by exactly that rotation (Hughes & Winget's update is
  incrementally objective) and adds none;
* a stretch path with fixed principal axes, split into k increments, converges to the Cauchy-log-strain law
  sigma = 2G ln V + lambda ln J I at second order in the step (the error falls ~4x from 4 to 8 increments);
* a path whose principal axes turn (simple shear) ends away from that law: the rate form depends on the path,
  which is why it is solved along one load path (docs/fem.md);
* the stored stress integrates as the expression it was evaluated from (the quadrature points and their order).

The stress is read through one scalar, sigma : A / volume with a fixed full matrix A.
"""
from __future__ import annotations

import numpy as np
import pytest

from fem import core

pytestmark = pytest.mark.fem

SHEAR, NU = 29.0e9, 0.3
LAMBDA = 2.0 * SHEAR * NU / (1.0 - 2.0 * NU)
PROBE = np.array([[0.3, -1.1, 0.7], [0.9, 0.2, -0.4], [-0.6, 0.8, 1.3]])


@pytest.fixture(scope="module")
def cube(fem_cache):
    """A unit cube, a P2 displacement, the rate history on it, and two compiled reads of sigma : A."""
    import ufl
    from dolfinx import fem as dfem, mesh as dmesh
    from mpi4py import MPI

    from fem.rate_history import RateHistory

    mesh = dmesh.create_unit_cube(MPI.COMM_WORLD, 2, 2, 2)
    space = dfem.VectorFunctionSpace(mesh, ("Lagrange", 2))
    u = dfem.Function(space)
    history = RateHistory(mesh, space, u, SHEAR, NU)
    probe = dfem.Constant(mesh, PROBE)
    dx = ufl.dx(metadata={"quadrature_degree": core.VOLUME_QUADRATURE_DEGREE, "quadrature_scheme": "default"})
    return {"u": u, "history": history,
            "stored": dfem.form(ufl.inner(history.previous_stress, probe) * dx),
            "trial": dfem.form(ufl.inner(history.stress_expression, probe) * dx)}


def assemble(form) -> float:
    from dolfinx import fem as dfem

    return float(dfem.assemble_scalar(form))


def run_path(cube, gradients) -> np.ndarray:
    """The stored (homogeneous) Cauchy stress after committing each gradient of the path in turn, from rest."""
    history = cube["history"]
    cube["u"].x.array[:] = 0.0
    history.previous_stress.x.array[:] = 0.0
    history.previous_displacement.x.array[:] = 0.0
    for gradient in gradients:
        displacement = gradient - np.eye(3)
        cube["u"].interpolate(lambda x: displacement @ x)
        history.commit()
    tensors = history.previous_stress.x.array.reshape(-1, 3, 3)
    assert np.allclose(tensors, tensors[0], rtol=0.0, atol=1e-9 * np.abs(tensors).max())  # homogeneous
    return tensors[0].copy()


def cauchy_log_strain(gradient: np.ndarray) -> np.ndarray:
    values, vectors = np.linalg.eigh(gradient @ gradient.T)
    log_v = vectors @ np.diag(0.5 * np.log(values)) @ vectors.T
    return 2.0 * SHEAR * log_v + LAMBDA * np.trace(log_v) * np.eye(3)


def rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def stretch(strain: float) -> np.ndarray:
    """Principal stretches along the axes (no turning): compression with lateral extension."""
    return np.diag([1.0 - strain, 1.0 + 0.4 * strain, 1.0 + 0.1 * strain])


def stretch_path(strain: float, increments: int) -> list[np.ndarray]:
    return [stretch(strain * k / increments) for k in range(1, increments + 1)]


def test_rigid_rotation_increment_carries_the_stress(cube):
    """From a stretched state, the increment F -> R F gives R sigma R^T exactly (and no strain)."""
    path = stretch_path(0.05, 8)
    before = run_path(cube, path)
    turn = rotation(0.3)
    after = run_path(cube, path + [turn @ path[-1]])
    np.testing.assert_allclose(after, turn @ before @ turn.T, rtol=0.0, atol=1e-10 * np.abs(before).max())


def test_fixed_axes_path_converges_to_the_log_strain_law_at_second_order(cube):
    """A 6 % compression path in 4 and 8 increments against sigma = 2G ln V + lambda ln J I: the error falls by
    ~4 (second order), and at 8 increments it is below 1e-4 of the stress."""
    exact = cauchy_log_strain(stretch(0.06))
    errors = [np.abs(run_path(cube, stretch_path(0.06, k)) - exact).max() / np.abs(exact).max() for k in (4, 8)]
    assert errors[1] < 1e-4
    assert 3.5 < errors[0] / errors[1] < 4.5


def test_turning_axes_path_depends_on_the_path(cube):
    """Simple shear to gamma = 0.3 in 64 increments (axes turn as it shears) ends away from the total law, by more
    than the step error of the fixed-axes path, in the shear stress (the rate form's path dependence)."""
    shear = lambda gamma: np.array([[1.0, gamma, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])  # noqa: E731
    rate = run_path(cube, [shear(0.3 * k / 64) for k in range(1, 65)])
    total = cauchy_log_strain(shear(0.3))
    difference = np.abs(rate - total).max() / np.abs(total).max()
    assert difference > 1e-3  # Jaumann's simple-shear stress tau = G sin(gamma) against the log law's
    assert rate[0, 1] == pytest.approx(SHEAR * np.sin(0.3), rel=2e-3)


def test_stored_stress_integrates_as_its_expression(cube):
    """After a commit on a non-homogeneous field the stored quadrature values integrate exactly as the stress
    expression they came from (same points, same order): the check fails if points or components are permuted."""
    history = cube["history"]
    history.previous_stress.x.array[:] = 0.0
    history.previous_displacement.x.array[:] = 0.0
    cube["u"].interpolate(lambda x: np.vstack([0.01 * x[1] ** 2, -0.02 * x[0] * x[2], 0.015 * x[2] ** 2]))
    trial = assemble(cube["trial"])
    history.commit()
    assert assemble(cube["stored"]) == pytest.approx(trial, rel=1e-12)
    assert abs(trial) > 1e6
