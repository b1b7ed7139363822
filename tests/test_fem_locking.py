"""The elements against the plane-strain Lame cylinder (fem.locking_check): the closed form, and volumetric locking.

* The package's P2 tetrahedra converge to Lame's u_r(a) (4 x 8 cells, nu = 0.3: within 5e-4).
* The paper's 20-node brick with reduced 2x2x2 integration (C3D20R) does not lock: at nu = 0.499 on the
  coarsest mesh (2 x 4 cells) it is within 1e-3 of Lame.
* The same brick fully integrated (3x3x3, C3D20) does lock there, short by more than 5 %: the check can tell
  a locking element from one that does not, and the quadrature degrees are what the names say.
"""
from __future__ import annotations


import pytest

from fem import locking_check

pytestmark = pytest.mark.fem


@pytest.fixture(scope="module")
def ratio(fem_cache):
    def displacement_ratio(element: str, poisson: float, radial_cells: int, angular_cells: int) -> float:
        value, _ = locking_check.inner_displacement(locking_check.ELEMENTS[element], poisson, radial_cells,
                                                    angular_cells)
        return value / locking_check.lame_inner_displacement(poisson)

    return displacement_ratio


def test_p2_tetrahedra_converge_to_lame(ratio):
    assert ratio("p2_tetrahedra", 0.3, 4, 8) == pytest.approx(1.0, abs=5e-4)


def test_reduced_20_node_brick_does_not_lock(ratio):
    assert ratio("c3d20r", 0.499, 2, 4) == pytest.approx(1.0, abs=1e-3)


def test_fully_integrated_20_node_brick_locks(ratio):
    assert ratio("c3d20", 0.499, 2, 4) < 0.95
