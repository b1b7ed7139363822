"""gmsh meshes of the sphere, graded toward the contact pole(s), second-order (curved) geometry.

Element size is ``contact_size`` inside a ball of radius ``contact_zone`` around each pole
(where the plate touches), then grows linearly with distance to ``far_size``. Both sizes are
given in metres; :func:`contact_sizes` derives them from a contact radius a (size a/N).
gmsh runs single-threaded (General.NumThreads = 1): its 3D mesher is not deterministic with
several threads.

Physical tags: surfaces/curves SPHERE = 1 (the free/contact surface), then the symmetry
planes PLANE_X0 = 2 (x = 0, or the axis r = 0), PLANE_Y0 = 3 (y = 0, or the equator z = 0),
PLANE_Z0 = 4 (z = 0, 3D only).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import fem  # noqa: F401  (sets the form cache directory)

SPHERE, PLANE_X0, PLANE_Y0, PLANE_Z0 = 1, 2, 3, 4
INNER, SLAB_FACES = 1, 4  # the quarter-annulus slab of the locking check (quarter_annulus_slab)
_GMSH_READY = False

# Defaults (documented in docs/fem.md): elements per contact radius at the contact, the zone
# of uniform fine size in contact radii, the far size as a fraction of R, the size gradient.
ELEMENTS_PER_CONTACT_RADIUS = 4.0
CONTACT_ZONE_FACTOR = 1.0
FAR_SIZE_FRACTION = 0.2
SIZE_GRADIENT = 0.5


@dataclass(frozen=True)
class MeshSpec:
    radius_m: float
    contact_size_m: float
    contact_zone_m: float
    far_size_m: float

    def as_dict(self) -> dict[str, float]:
        return {"radius_m": self.radius_m, "contact_size_m": self.contact_size_m,
                "contact_zone_m": self.contact_zone_m, "far_size_m": self.far_size_m}


def contact_sizes(radius_m: float, contact_radius_m: float,
                  elements_per_contact_radius: float = ELEMENTS_PER_CONTACT_RADIUS,
                  far_size_fraction: float = FAR_SIZE_FRACTION) -> MeshSpec:
    """Mesh sizes for a contact of radius a: a/N at the contact, over a zone of CONTACT_ZONE_FACTOR a."""
    far = far_size_fraction * radius_m
    contact = min(contact_radius_m / elements_per_contact_radius, far)
    return MeshSpec(radius_m, contact, CONTACT_ZONE_FACTOR * contact_radius_m, far)


def _initialise(name: str):
    import gmsh  # lazy: heavy and optional, fem/ imports without FEniCSx

    global _GMSH_READY
    if not _GMSH_READY:
        gmsh.initialize()
        _GMSH_READY = True
    gmsh.clear()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.NumThreads", 1)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.model.add(name)
    return gmsh


def _size_field(gmsh, points: list[int], spec: MeshSpec, dimension: int) -> None:
    distance = gmsh.model.mesh.field.add("Distance")
    gmsh.model.mesh.field.setNumbers(distance, "PointsList", points)
    threshold = gmsh.model.mesh.field.add("Threshold")
    gmsh.model.mesh.field.setNumber(threshold, "InField", distance)
    gmsh.model.mesh.field.setNumber(threshold, "SizeMin", spec.contact_size_m)
    gmsh.model.mesh.field.setNumber(threshold, "SizeMax", spec.far_size_m)
    gmsh.model.mesh.field.setNumber(threshold, "DistMin", spec.contact_zone_m)
    gmsh.model.mesh.field.setNumber(threshold, "DistMax", spec.contact_zone_m
                                    + (spec.far_size_m - spec.contact_size_m) / SIZE_GRADIENT)
    gmsh.model.mesh.field.setAsBackgroundMesh(threshold)


def _to_dolfinx(gmsh, dimension: int):
    from mpi4py import MPI  # lazy: heavy and optional, fem/ imports without FEniCSx
    from dolfinx.io import gmshio

    gmsh.model.mesh.generate(dimension)
    gmsh.model.mesh.setOrder(2)
    mesh, _, facet_tags = gmshio.model_to_mesh(gmsh.model, MPI.COMM_SELF, 0, gdim=dimension)
    gmsh.clear()
    return mesh, facet_tags


def axisymmetric_quarter_disk(spec: MeshSpec):
    """Quarter disk r, z >= 0 of the meridian plane; the pole (0, R) is where the plate touches."""
    gmsh = _initialise("axisymmetric_sphere")
    radius = spec.radius_m
    geo = gmsh.model.geo
    centre, equator, pole = geo.addPoint(0, 0, 0), geo.addPoint(radius, 0, 0), geo.addPoint(0, radius, 0)
    arc = geo.addCircleArc(equator, centre, pole)
    axis = geo.addLine(pole, centre)
    base = geo.addLine(centre, equator)
    loop = geo.addCurveLoop([base, arc, axis])
    surface = geo.addPlaneSurface([loop])
    geo.synchronize()
    gmsh.model.addPhysicalGroup(1, [arc], SPHERE)
    gmsh.model.addPhysicalGroup(1, [axis], PLANE_X0)
    gmsh.model.addPhysicalGroup(1, [base], PLANE_Y0)
    gmsh.model.addPhysicalGroup(2, [surface], 1)
    _size_field(gmsh, [pole], spec, 2)
    gmsh.option.setNumber("Mesh.Algorithm", 6)
    return _to_dolfinx(gmsh, 2)


def octant(spec: MeshSpec):
    """Sphere octant x, y, z >= 0; the three poles on the axes are where the plates touch."""
    gmsh = _initialise("sphere_octant")
    radius = spec.radius_m
    occ = gmsh.model.occ
    occ.addSphere(0, 0, 0, radius, 1, 0.0, math.pi / 2, math.pi / 2)
    occ.synchronize()
    sphere_faces, planes = [], {PLANE_X0: [], PLANE_Y0: [], PLANE_Z0: []}
    for dim, tag in gmsh.model.getEntities(2):
        x, y, z = gmsh.model.occ.getCenterOfMass(dim, tag)
        if min(x, y, z) > 1e-6 * radius:
            sphere_faces.append(tag)
        else:
            planes[(PLANE_X0, PLANE_Y0, PLANE_Z0)[min(range(3), key=lambda i: abs((x, y, z)[i]))]].append(tag)
    gmsh.model.addPhysicalGroup(2, sphere_faces, SPHERE)
    for tag, faces in planes.items():
        gmsh.model.addPhysicalGroup(2, faces, tag)
    gmsh.model.addPhysicalGroup(3, [1], 1)
    poles = []
    for dim, tag in gmsh.model.getEntities(0):
        x, y, z = gmsh.model.getValue(dim, tag, [])
        if max(x, y, z) > 0.5 * radius:
            poles.append(tag)
    if len(poles) != 3:
        raise RuntimeError(f"expected the three poles of the octant as gmsh points, found {len(poles)}")
    _size_field(gmsh, poles, spec, 3)
    gmsh.option.setNumber("Mesh.Algorithm", 6)
    gmsh.option.setNumber("Mesh.Algorithm3D", 1)
    return _to_dolfinx(gmsh, 3)


def quarter_annulus_slab(inner_radius_m: float, outer_radius_m: float, thickness_m: float, radial_cells: int,
                         angular_cells: int, hexahedra: bool):
    """A quarter annulus a <= r <= b, x, y >= 0, extruded by one layer of cells to z = t, structured
    (transfinite): hexahedra (recombined) or tetrahedra, second-order (curved) geometry. The plane-strain
    Lame cylinder of :mod:`fem.locking_check`. Facet tags: INNER = 1 (r = a), PLANE_X0, PLANE_Y0 (as the
    sphere meshes), SLAB_FACES = 4 (z = 0 and z = t)."""
    gmsh = _initialise("quarter_annulus")
    geo = gmsh.model.geo
    centre = geo.addPoint(0, 0, 0)
    corners = [geo.addPoint(inner_radius_m, 0, 0), geo.addPoint(outer_radius_m, 0, 0),
               geo.addPoint(0, outer_radius_m, 0), geo.addPoint(0, inner_radius_m, 0)]
    bottom = geo.addLine(corners[0], corners[1])
    outer = geo.addCircleArc(corners[1], centre, corners[2])
    side = geo.addLine(corners[2], corners[3])
    inner = geo.addCircleArc(corners[3], centre, corners[0])
    surface = geo.addPlaneSurface([geo.addCurveLoop([bottom, outer, side, inner])])
    for line in (bottom, side):
        geo.mesh.setTransfiniteCurve(line, radial_cells + 1)
    for arc in (outer, inner):
        geo.mesh.setTransfiniteCurve(arc, angular_cells + 1)
    geo.mesh.setTransfiniteSurface(surface)
    if hexahedra:
        geo.mesh.setRecombine(2, surface)
    extruded = geo.extrude([(2, surface)], 0, 0, thickness_m, numElements=[1], recombine=hexahedra)
    geo.synchronize()
    gmsh.model.addPhysicalGroup(3, [tag for dim, tag in extruded if dim == 3], 1)
    groups = {INNER: [], PLANE_X0: [], PLANE_Y0: [], SLAB_FACES: []}
    tolerance = 1e-9 * outer_radius_m
    for dim, tag in gmsh.model.getEntities(2):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(dim, tag)
        if abs(z1 - z0) < tolerance:
            groups[SLAB_FACES].append(tag)
        elif abs(x0) < tolerance and abs(x1) < tolerance:
            groups[PLANE_X0].append(tag)
        elif abs(y0) < tolerance and abs(y1) < tolerance:
            groups[PLANE_Y0].append(tag)
        elif max(x1, y1) < inner_radius_m + tolerance:
            groups[INNER].append(tag)
    for group, tags in groups.items():
        gmsh.model.addPhysicalGroup(2, tags, group)
    return _to_dolfinx(gmsh, 3)
