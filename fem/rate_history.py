"""The last converged state of a rate material along a load path on one mesh (core.RATE_MATERIALS).

A hypoelastic material's stress is not a function of the current deformation alone: each increment updates the
stress of the last converged state (core.jaumann_cauchy_stress). That state lives here, as the Cauchy stress at
the volume quadrature points of the residual's measure and the displacement it was reached with.
"""
from __future__ import annotations

import numpy as np

import fem  # noqa: F401  (form cache directory)
from fem import core


class RateHistory:
    """The last converged state of a rate material on one mesh: its Cauchy stress at the volume quadrature points
    (a quadrature-space field) and its displacement. ``stress_expression`` is the stress of the current trial
    displacement (core.jaumann_cauchy_stress from that state); :meth:`commit` evaluates it at the quadrature points
    and makes the current state the last converged one."""

    def __init__(self, msh, displacement_space, displacement, shear_pa: float, poisson: float):
        import basix  # lazy: heavy and optional, fem/ imports without FEniCSx
        import ufl
        from dolfinx import fem as dfem

        element = ufl.TensorElement("Quadrature", msh.ufl_cell(), degree=core.VOLUME_QUADRATURE_DEGREE,
                                    quad_scheme="default")
        self.stress_space = dfem.FunctionSpace(msh, element)
        self.previous_stress = dfem.Function(self.stress_space)
        self.previous_displacement = dfem.Function(displacement_space)
        self.displacement = displacement
        identity = ufl.Identity(3)
        self.stress_expression = core.jaumann_cauchy_stress(
            identity + ufl.grad(displacement), identity + ufl.grad(self.previous_displacement), self.previous_stress,
            shear_pa, poisson)
        points, _ = basix.make_quadrature(basix.CellType.tetrahedron, core.VOLUME_QUADRATURE_DEGREE)
        self.evaluator = dfem.Expression(self.stress_expression, points)
        self.cells = np.arange(msh.topology.index_map(3).size_local, dtype=np.int32)
        dofmap = self.stress_space.dofmap
        self.block_size = dofmap.index_map_bs
        self.cell_dofs = dofmap.list.array.reshape(self.cells.size, -1)
        if self.cell_dofs.shape[1] * self.block_size != points.shape[0] * 9:
            raise RuntimeError(f"quadrature space has {self.cell_dofs.shape[1] * self.block_size} values a cell, "
                               f"the rule {points.shape[0]} points")

    def commit(self) -> None:
        values = self.evaluator.eval(self.cells).reshape(self.cells.size, -1)  # per cell: point-major, then component
        stored = self.previous_stress.x.array.reshape(-1, self.block_size)
        stored[self.cell_dofs.reshape(-1)] = values.reshape(-1, self.block_size)
        self.previous_stress.x.scatter_forward()
        self.previous_displacement.x.array[:] = self.displacement.x.array
        self.previous_displacement.x.scatter_forward()
