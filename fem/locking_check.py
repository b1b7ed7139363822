"""Volumetric locking of the candidate elements, on a problem with a closed form: the plane-strain Lame cylinder.

A thick cylinder a <= r <= b under an inner pressure p, plane strain (u_z = 0), small-strain Hooke. Its radial
displacement (Timoshenko & Goodier 1970, sec. 30; e.g. Barber, Elasticity, 2010, sec. 8.3.1) is

    u_r(r) = (1 + nu)/E * p a^2/(b^2 - a^2) * [(1 - 2 nu) r + b^2/r]                                   [m]

and as nu -> 1/2 the field becomes isochoric, which elements that lock cannot represent: they return too small a
u_r. The quarter section is meshed structured (fem.mesh.quarter_annulus_slab), one cell layer thick, and u_r is
averaged over the inner face. Elements (docs/fem.md, "Candidate: the element"):

* ``p2_tetrahedra``: the package's element, 10-node quadratic tetrahedra, quadrature degree 2 (exact here);
* ``c3d20r``: the paper's, 20-node serendipity bricks with reduced 2x2x2 Gauss integration (Abaqus C3D20R);
* ``c3d20``: the same with full 3x3x3 integration (C3D20), the element reduced integration is there to relieve.

(27-node bricks at 2x2x2 were tried and left out: they have zero-energy modes, and one solve of four returned NaN.)

Basix' serendipity element spans the same 20 polynomials as the 20-node brick (Arnold & Awanou 2011: superlinear
degree <= 2) with moment degrees of freedom, so its solution is the 20-node element's; the geometry here is the
27-node (Q2) map of gmsh's second-order bricks rather than a 20-node one.
"""
from __future__ import annotations

from dataclasses import dataclass

from fem import core, mesh as fmesh

INNER_RADIUS_M, OUTER_RADIUS_M, THICKNESS_M = 1.0, 2.0, 0.25
YOUNG_PA, PRESSURE_PA = 1.0, 1.0


@dataclass(frozen=True)
class Element:
    label: str
    hexahedra: bool
    family: str
    quadrature_degree: int  # on bricks, basix' Gauss-Jacobi degree d uses (d + 2) // 2 points a direction


ELEMENTS = {"p2_tetrahedra": Element("P2 tetrahedra (package)", False, "Lagrange", 2),
            "c3d20r": Element("20-node brick, 2x2x2 (C3D20R, paper)", True, "S", 3),
            "c3d20": Element("20-node brick, 3x3x3 (C3D20)", True, "S", 5)}


def lame_inner_displacement(poisson: float, young_pa: float = YOUNG_PA, pressure_pa: float = PRESSURE_PA,
                            inner_radius_m: float = INNER_RADIUS_M, outer_radius_m: float = OUTER_RADIUS_M) -> float:
    """u_r(a) of the plane-strain Lame cylinder [m] (module docstring)."""
    a, b = inner_radius_m, outer_radius_m
    return (1.0 + poisson) / young_pa * pressure_pa * a ** 2 / (b ** 2 - a ** 2) * ((1.0 - 2.0 * poisson) * a
                                                                                     + b ** 2 / a)


def inner_displacement(element: Element, poisson: float, radial_cells: int, angular_cells: int) -> tuple[float, int]:
    """FEM u_r averaged over r = a [m], and the number of displacement DOFs."""
    import ufl  # lazy: heavy and optional, fem/ imports without FEniCSx
    from dolfinx import fem as dfem
    from dolfinx.fem import petsc as fpetsc

    msh, facet_tags = fmesh.quarter_annulus_slab(INNER_RADIUS_M, OUTER_RADIUS_M, THICKNESS_M, radial_cells,
                                                 angular_cells, element.hexahedra)
    V = dfem.VectorFunctionSpace(msh, (element.family, 2))
    shear = YOUNG_PA / (2.0 * (1.0 + poisson))
    lam = core.lame_lambda(shear, poisson)
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    dx = ufl.dx(domain=msh, metadata={"quadrature_degree": element.quadrature_degree})
    ds = ufl.Measure("ds", domain=msh, subdomain_data=facet_tags)
    normal = ufl.FacetNormal(msh)
    strain = lambda w: ufl.sym(ufl.grad(w))  # noqa: E731
    bilinear = (2.0 * shear * ufl.inner(strain(u), strain(v)) + lam * ufl.div(u) * ufl.div(v)) * dx
    linear = -PRESSURE_PA * ufl.dot(normal, v) * ds(fmesh.INNER)
    bcs = []
    for component, tag in ((0, fmesh.PLANE_X0), (1, fmesh.PLANE_Y0), (2, fmesh.SLAB_FACES)):
        # serendipity DOFs are moments, not point values: the zero is imposed as a zero function
        collapsed, _ = V.sub(component).collapse()
        dofs = dfem.locate_dofs_topological((V.sub(component), collapsed), 2, facet_tags.find(tag))
        bcs.append(dfem.dirichletbc(dfem.Function(collapsed), dofs, V.sub(component)))
    problem = fpetsc.LinearProblem(bilinear, linear, bcs=bcs, petsc_options={
        "ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"})
    solution = problem.solve()
    area = dfem.assemble_scalar(dfem.form(1.0 * ds(fmesh.INNER)))
    radial = dfem.assemble_scalar(dfem.form(-ufl.dot(solution, normal) * ds(fmesh.INNER)))
    return float(radial / area), V.dofmap.index_map.size_local * V.dofmap.index_map_bs


def locking_table(poissons=(0.3, 0.49, 0.499), meshes=((2, 4), (4, 8))) -> list[dict]:
    """u_r(a)/u_Lame for every element, Poisson ratio and (radial, angular) cell count."""
    rows = []
    for radial_cells, angular_cells in meshes:
        for name, element in ELEMENTS.items():
            for nu in poissons:
                value, dofs = inner_displacement(element, nu, radial_cells, angular_cells)
                rows.append({"element": name, "label": element.label, "radial_cells": radial_cells,
                             "angular_cells": angular_cells, "dofs": dofs, "poisson_ratio": nu,
                             "displacement_ratio": value / lame_inner_displacement(nu)})
    return rows

