"""The composite normal contact law a case asks for: base law (+ roughness) (+ lateral extension).

A case names the combination in its ``[law]`` table, e.g.
``law = {base = "tatara", lateral_extension = true, roughness = "none"}``.
This module turns that table into a :class:`ContactLaw` whose vectorised methods are
what the analytic references, the tests and the YADE adapter all call.

The lateral-extension (Poisson) coupling is not a pair law: it depends on the other
contacts of each grain, so :class:`ContactLaw` only carries the flag; the per-grain
offsets live in :mod:`analysis.contact.lateral_extension`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from analysis.contact import hertz
from analysis.schema import CaseError, Field

RIGID_PLANE = np.inf

BASE_LAWS: dict[str, ModuleType] = {"hertz": hertz}
ROUGHNESS_LAWS: dict[str, ModuleType] = {}


@dataclass(frozen=True)
class ContactLaw:
    """Normal force law for one material (E, nu) between grains or against rigid walls."""

    base: str
    young_pa: float
    poisson: float
    lateral_extension: bool = False
    roughness: str = "none"
    parameters: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """Short name used in result tables, e.g. ``tatara+lateral_extension``."""
        parts = [self.base]
        if self.roughness != "none":
            parts.append(self.roughness)
        if self.lateral_extension:
            parts.append("lateral_extension")
        return "+".join(parts)

    @property
    def is_stock_hertz(self) -> bool:
        """True when YADE's own Hertz-Mindlin law is exact for grain-grain contacts."""
        return self.base == "hertz" and self.roughness == "none" and not self.lateral_extension

    def _kernel(self) -> ModuleType:
        return BASE_LAWS[self.base]

    def normal_force(self, overlap_m: ArrayLike, radius_m: ArrayLike,
                     partner_radius_m: ArrayLike = RIGID_PLANE) -> np.ndarray:
        """Pair force [N] at total overlap [m] (lateral extension not included)."""
        return self._kernel().normal_force(overlap_m, radius_m, self.young_pa, self.poisson,
                                           partner_radius_m, **self.parameters)

    def normal_stiffness(self, overlap_m: ArrayLike, radius_m: ArrayLike,
                         partner_radius_m: ArrayLike = RIGID_PLANE) -> np.ndarray:
        """Tangent pair stiffness dF/d(overlap) [N/m]."""
        return self._kernel().normal_stiffness(overlap_m, radius_m, self.young_pa, self.poisson,
                                               partner_radius_m, **self.parameters)

    def overlap_from_force(self, force_n: ArrayLike, radius_m: ArrayLike,
                           partner_radius_m: ArrayLike = RIGID_PLANE) -> np.ndarray:
        """Inverse of :meth:`normal_force` [m]."""
        return self._kernel().overlap_from_force(force_n, radius_m, self.young_pa, self.poisson,
                                                 partner_radius_m, **self.parameters)


def make_law(law_table: dict[str, Any], young_pa: float, poisson: float) -> ContactLaw:
    """Build the :class:`ContactLaw` of a validated case ``[law]`` table."""
    table = dict(law_table)
    base = table.pop("base", "hertz")
    lateral = bool(table.pop("lateral_extension", False))
    roughness = table.pop("roughness", "none")
    parameters = {key: value for key, value in table.items() if key in law_parameter_names(base, roughness)}
    return ContactLaw(base=base, young_pa=float(young_pa), poisson=float(poisson),
                      lateral_extension=lateral, roughness=roughness, parameters=parameters)


def law_parameter_names(base: str, roughness: str) -> set[str]:
    """Names of the ``[law]`` keys that the chosen base and roughness use."""
    return set()


def law_fields() -> dict[str, Field]:
    """Schema of the case ``[law]`` table."""
    return {
        "base": Field(str, "hertz", "-", "Smooth base law of every contact.", choices=tuple(BASE_LAWS)),
        "lateral_extension": Field(bool, False, "-",
                                   "Add Tatara's lateral extension (Poisson effect) of each grain to its overlaps."),
        "roughness": Field(str, "none", "-", "Surface-roughness model on top of the base law.",
                           choices=("none", *ROUGHNESS_LAWS)),
    }


def validate_law(config: dict[str, Any]) -> None:
    """Cross-field checks of a validated case's ``[law]`` table (raises :class:`CaseError`)."""
    law = config["law"]
    if law["lateral_extension"] and law["base"] == "linear":
        raise CaseError("law.lateral_extension", "is defined for the elastic bases (hertz, tatara), not 'linear'")
