"""Normal contact laws, one module per law.

Every law module exposes the same vectorised kernels, all in SI units, for a
sphere of radius ``radius_m`` pressed against a partner of radius
``partner_radius_m`` (``numpy.inf`` = a rigid plane, the default):

* ``normal_force(overlap_m, radius_m, young_pa, poisson, partner_radius_m=inf, ...)`` -> N
* ``normal_stiffness(overlap_m, ...)`` -> tangent dF/d(overlap), N/m
* ``overlap_from_force(force_n, ...)`` -> m

``overlap`` is the total approach of the two centres at that contact (for a
rigid plane: the approach of the grain centre toward the wall).
The composite law a case asks for is built by :mod:`analysis.contact.law`.
"""
