"""Finite-element single-grain references (FEniCSx 0.5 + gmsh 4.8) for the stiffness study.

Two problems, both for one elastic sphere of radius R between rigid frictionless plates:

* :mod:`fem.uniaxial` -- a diametral pair of plates, axisymmetric (r, z) model: plate force F
  and equator radial displacement U(R) against total strain delta/R (compare Tatara 1991, Eq. 6.1).
* :mod:`fem.isotropic` -- six plates all moving in by delta, one octant with three symmetry
  planes: sigma' = F/(2R - 2 delta)^2, delta and K0 = d sigma'/d eps_v from displacement probes.

Material: compressible neo-Hookean (see docs/fem.md for why); contact: frictionless penalty
against the rigid plate; P2 displacements on second-order (curved) gmsh meshes graded toward
the contact poles. Importing this package points the FEniCSx form cache at ``<repo>/.cache``
(git-ignored) unless ``XDG_CACHE_HOME`` is already set.
"""
from __future__ import annotations

import os
from pathlib import Path

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("XDG_CACHE_HOME", str(REPOSITORY_ROOT / ".cache"))
os.environ.setdefault("OMP_NUM_THREADS", "1")

