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

from analysis.contact import hertz, linear, rough_gt, rough_power, tatara
from analysis.contact.lateral_extension import LATERAL_EXTENSION_ONSETS
from analysis.schema import CaseError, Field, in_interval, positive

RIGID_PLANE = np.inf
DEFAULT_RMS_ROUGHNESS_M = rough_gt.DEFAULT_RMS_ROUGHNESS_M  # the default of law.rms_roughness_m

BASE_LAWS: dict[str, ModuleType] = {"hertz": hertz, "tatara": tatara, "linear": linear}
ROUGHNESS_LAWS: dict[str, ModuleType] = {"rough_gt": rough_gt, "rough_power": rough_power}

# Every law parameter a case can set; which ones a law uses: law_parameter_names().
PARAMETER_FIELDS: dict[str, Field] = {
    "rms_roughness_m": Field(float, rough_gt.DEFAULT_RMS_ROUGHNESS_M, "m",
                             "rms roughness sigma_s of a grain surface (walls are smooth; two grains combine to "
                             "sqrt(2) sigma_s). Default 0.25 um, silica-sand-like 1 mm grain; sweeps 0.05-1 um.",
                             check=positive),
    "asperity_radius_m": Field(float, rough_gt.DEFAULT_ASPERITY_RADIUS_M, "m",
                               "rough_gt: asperity summit radius beta (default 50 um: sigma_s/beta = 5e-3).",
                               check=positive),
    "asperity_density_product": Field(float, rough_gt.DEFAULT_ASPERITY_DENSITY_PRODUCT, "-",
                                      "rough_gt: eta beta sigma_s, summit areal density eta times summit radius "
                                      "times rms roughness (typical 0.03-0.05; default 0.04: eta = 3.2e9 /m^2).",
                                      check=positive),
    "roughness_exponent": Field(float, rough_power.DEFAULT_EXPONENT, "-",
                                "rough_power: light-load exponent p of F ~ delta^p (2 gives stiffness ~ F^(1/2)).",
                                check=in_interval(1.5, 10.0, closed_high=True)),
    "transition_alpha": Field(float, rough_power.DEFAULT_TRANSITION_ALPHA, "-",
                              "rough_power: GJM roughness parameter alpha = sigma R*/a0^2 at which the law joins "
                              "the offset smooth base law.", check=in_interval(1e-4, 1.0, closed_high=True)),
    "linear_calibration_overlap_m": Field(float, linear.DEFAULT_CALIBRATION_OVERLAP_M, "m",
                                          "linear: overlap at which k delta equals the Hertz force.", check=positive),
}

_BASE_PARAMETERS = {"hertz": (), "tatara": (), "linear": ("linear_calibration_overlap_m",)}
_ROUGHNESS_PARAMETERS = {
    "none": (),
    "rough_gt": ("rms_roughness_m", "asperity_radius_m", "asperity_density_product"),
    "rough_power": ("rms_roughness_m", "roughness_exponent", "transition_alpha"),
}


@dataclass(frozen=True)
class ContactLaw:
    """Normal force law for one material (E, nu) between grains or against rigid walls.

    Frozen; hashable through a sorted view of ``parameters`` (usable as a cache key).
    """

    base: str
    young_pa: float
    poisson: float
    lateral_extension: bool = False
    lateral_extension_source: str = "equation_6_1"
    lateral_extension_onset: str = "contact"  # lateral_extension.onset_offset: the bulge from first touch or phased in
    roughness: str = "none"
    parameters: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """Short name used in result tables, e.g. ``tatara+lateral_extension``.

        A rough law with a non-default rms roughness carries it, e.g. ``hertz+rough_power@0.05um``,
        so the rows of a roughness sweep stay apart.
        """
        parts = [self.base]
        if self.roughness != "none":
            rms = self.parameters.get("rms_roughness_m", DEFAULT_RMS_ROUGHNESS_M)
            parts.append(self.roughness if rms == DEFAULT_RMS_ROUGHNESS_M else f"{self.roughness}@{rms * 1e6:g}um")
        if self.lateral_extension:
            parts.append("lateral_extension" if self.lateral_extension_source == "equation_6_1"
                         else f"lateral_extension_{self.lateral_extension_source}")
        return "+".join(parts)

    @property
    def is_stock_hertz(self) -> bool:
        """True when YADE's own Hertz-Mindlin law is exact for grain-grain contacts."""
        return self.base == "hertz" and self.roughness == "none" and not self.lateral_extension

    def __hash__(self) -> int:
        return hash((self.base, self.young_pa, self.poisson, self.lateral_extension, self.lateral_extension_source,
                     self.lateral_extension_onset, self.roughness,
                     tuple(sorted(self.parameters.items()))))

    def _kernel(self, force_guess_n: ArrayLike | None = None) -> tuple[ModuleType, dict[str, Any]]:
        """The module that computes this law and the keyword arguments it takes (a force guess only where a
        Tatara root solve can use it)."""
        if self.roughness != "none":
            module, kwargs = ROUGHNESS_LAWS[self.roughness], {"base": self.base, **self.parameters}
        else:
            module, kwargs = BASE_LAWS[self.base], dict(self.parameters)
        if force_guess_n is not None and self.base == "tatara" and module in (tatara, rough_power):
            kwargs["force_guess_n"] = force_guess_n
        return module, kwargs

    def normal_force(self, overlap_m: ArrayLike, radius_m: ArrayLike, partner_radius_m: ArrayLike = RIGID_PLANE,
                     force_guess_n: ArrayLike | None = None) -> np.ndarray:
        """Pair force [N] at total overlap [m] (lateral extension not included). ``force_guess_n`` [N], a force
        near the answer (a contact's current one), starts the root solve of laws that need one (Tatara)."""
        module, kwargs = self._kernel(force_guess_n)
        return module.normal_force(overlap_m, radius_m, self.young_pa, self.poisson, partner_radius_m, **kwargs)

    def normal_stiffness(self, overlap_m: ArrayLike, radius_m: ArrayLike,
                         partner_radius_m: ArrayLike = RIGID_PLANE) -> np.ndarray:
        """Tangent pair stiffness dF/d(overlap) [N/m]."""
        module, kwargs = self._kernel()
        return module.normal_stiffness(overlap_m, radius_m, self.young_pa, self.poisson, partner_radius_m, **kwargs)

    def normal_curvature(self, overlap_m: ArrayLike, radius_m: ArrayLike, partner_radius_m: ArrayLike = RIGID_PLANE,
                         relative_step: float = 1e-4) -> np.ndarray:
        """d^2F/d(overlap)^2 [N/m^2]: the central difference of :meth:`normal_stiffness` over +-``relative_step``
        of the overlap (truncation ~relative_step^2 of the curvature; every kernel gives its slope)."""
        overlap = np.asarray(overlap_m, dtype=float)
        step = relative_step * overlap
        return (self.normal_stiffness(overlap + step, radius_m, partner_radius_m)
                - self.normal_stiffness(overlap - step, radius_m, partner_radius_m)) / (2.0 * step)

    def pair_constants(self, radius_m: ArrayLike, partner_radius_m: ArrayLike = RIGID_PLANE) -> dict[str, Any]:
        """The law's constants for a set of contacts that depend on their radii only (rough_power's joint), for
        :meth:`normal_force_and_stiffness` to evaluate the same contacts many times; {} for laws without any."""
        module, kwargs = self._kernel()
        if not hasattr(module, "pair_constants"):
            return {}
        return module.pair_constants(radius_m, self.young_pa, self.poisson, partner_radius_m, **kwargs)

    def normal_force_and_stiffness(self, overlap_m: ArrayLike, radius_m: ArrayLike,
                                   partner_radius_m: ArrayLike = RIGID_PLANE,
                                   force_guess_n: ArrayLike | None = None,
                                   constants: dict[str, Any] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(:meth:`normal_force`, :meth:`normal_stiffness`) in one evaluation where the kernel offers it
        (Tatara's root solve is then done once, started from ``force_guess_n`` as in :meth:`normal_force`);
        ``constants``: :meth:`pair_constants` of the same contacts, if already computed."""
        module, kwargs = self._kernel(force_guess_n)
        kwargs.update(constants or {})
        if hasattr(module, "normal_force_and_stiffness"):
            return module.normal_force_and_stiffness(overlap_m, radius_m, self.young_pa, self.poisson,
                                                     partner_radius_m, **kwargs)
        return (self.normal_force(overlap_m, radius_m, partner_radius_m),
                self.normal_stiffness(overlap_m, radius_m, partner_radius_m))

    def overlap_from_force(self, force_n: ArrayLike, radius_m: ArrayLike,
                           partner_radius_m: ArrayLike = RIGID_PLANE) -> np.ndarray:
        """Inverse of :meth:`normal_force` [m]."""
        module, kwargs = self._kernel()
        return module.overlap_from_force(force_n, radius_m, self.young_pa, self.poisson, partner_radius_m, **kwargs)

    def force_exponent(self, force_n: ArrayLike, radius_m: ArrayLike,
                       partner_radius_m: ArrayLike = RIGID_PLANE) -> np.ndarray:
        """Local exponent d ln F / d ln(overlap) = k delta / F at force F [-]: 3/2 for Hertz, larger for a
        rough surface at light load. A contact's tangent is this / (3/2) times the Hertz tangent
        1.5 F/delta that YADE's Mindlin law (and its time steppers and servos) assume."""
        overlap = self.overlap_from_force(force_n, radius_m, partner_radius_m)
        return self.normal_stiffness(overlap, radius_m, partner_radius_m) * overlap / np.asarray(force_n, float)

    def hertz_secant_ratio(self, force_n: ArrayLike, radius_m: ArrayLike,
                           partner_radius_m: ArrayLike = RIGID_PLANE) -> np.ndarray:
        """F_law / F_Hertz at the overlap where the law carries F [-]: 1 for Hertz, ~0.2 for a rough surface
        (sigma_s = 0.25 um, R = 1 mm) at 0.1 MPa. YADE gives every new contact Hertz's kno; scaled by this
        ratio it starts near the law's force instead of several times above it."""
        overlap = self.overlap_from_force(force_n, radius_m, partner_radius_m)
        hertz_force = hertz.normal_force(overlap, radius_m, self.young_pa, self.poisson, partner_radius_m)
        return np.asarray(force_n, float) / hertz_force

    def roughness_parameter(self, force_n: ArrayLike, radius_m: ArrayLike,
                            partner_radius_m: ArrayLike = RIGID_PLANE) -> np.ndarray:
        """GJM alpha = sigma R*/a0^2 at force F (0 for a smooth law): alpha < 0.05 means Hertz-like."""
        if self.roughness == "none":
            return np.zeros(np.broadcast_shapes(np.shape(force_n), np.shape(radius_m), np.shape(partner_radius_m)))
        sigma = self.parameters.get("rms_roughness_m", PARAMETER_FIELDS["rms_roughness_m"].default)
        return rough_power.roughness_parameter(force_n, radius_m, self.young_pa, self.poisson, partner_radius_m,
                                               sigma)


def pair_overlap_at_stress(law: ContactLaw, stress_pa: float, radius_m: float) -> float:
    """Overlap [m] of two grains of radius ``radius_m`` [m] under ``law`` carrying the contact force scale of the
    stress ``stress_pa`` [Pa]:

        delta = delta_law(F),    F = sigma' (2R)^2,

    the force on one grain's cross-section (2R)^2 (one contact per face of its cube). The strain scale that the
    packings' servo gains, growth steps and replica displacements are written in (yade_scripts.cell, .preparation)."""
    return float(law.overlap_from_force(stress_pa * (2.0 * radius_m) ** 2, radius_m, radius_m))


def expanded_force_and_stiffness(force_n: ArrayLike, stiffness_n_per_m: ArrayLike, curvature_n_per_m2: ArrayLike,
                                 overlap_change_m: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """A pair law's force [N] and slope [N/m] at delta_0 + d from the second-order expansion of g = F^(2/3) about
    delta_0 (F_0 > 0):

        g = g_0 + g_1 d + g_2 d^2 / 2,   g_0 = F_0^(2/3),   g_1 = (2/3) F_0^(-1/3) k_0,
        g_2 = (2/3) F_0^(-1/3) c_0 - (2/9) F_0^(-4/3) k_0^2,   F = g^(3/2),   k = (3/2) g^(1/2) (g_1 + g_2 d),

    F_0, k_0, c_0 the law's force, slope and curvature at delta_0 (g and k clipped at 0). Why g: Hertz's g is linear
    in delta (g_2 = 0), so the expansion is exact for Hertz at any d and its error for Tatara is a small third-order
    term, also from an overlap delta_0 near 0, where the curvature of F itself diverges (~delta^-1/2) and a Taylor
    series of F overshoots (3.8-fold at 100 delta_0 for Hertz, growing as d^2): a contact just closed inside a
    neighbour's bulge under the phased onset has delta_0 = 2u_0 -> 0, and such an overshoot blew an N = 300 packing
    out of its box. No root solve: what the law adapter's per-step hook evaluates between law updates
    (yade_scripts.law_adapter.LawAdapter.reimpose_light_contacts)."""
    change = np.asarray(overlap_change_m, dtype=float)
    force = np.maximum(np.asarray(force_n, dtype=float), 1e-300)
    slope, curvature = np.asarray(stiffness_n_per_m, dtype=float), np.asarray(curvature_n_per_m2, dtype=float)
    root = force ** (1.0 / 3.0)
    g1 = (2.0 / 3.0) * slope / root
    g2 = (2.0 / 3.0) * curvature / root - (2.0 / 9.0) * slope ** 2 / (force * root)
    g = np.maximum(root ** 2 + change * (g1 + 0.5 * g2 * change), 0.0)
    return g ** 1.5, np.maximum(1.5 * np.sqrt(g) * (g1 + g2 * change), 0.0)


def make_law(law_table: dict[str, Any], young_pa: float, poisson: float) -> ContactLaw:
    """Build the :class:`ContactLaw` of a validated case ``[law]`` table."""
    table = dict(law_table)
    base = table.pop("base", "hertz")
    lateral = bool(table.pop("lateral_extension", False))
    source = table.pop("lateral_extension_source", "equation_6_1")
    onset = table.pop("lateral_extension_onset", "contact")
    roughness = table.pop("roughness", "none")
    if base not in BASE_LAWS:
        raise CaseError("law.base", f"unknown value {base!r}; allowed: {', '.join(map(repr, BASE_LAWS))}")
    if roughness != "none" and roughness not in ROUGHNESS_LAWS:
        raise CaseError("law.roughness", f"unknown value {roughness!r}; allowed: 'none', "
                                         f"{', '.join(map(repr, ROUGHNESS_LAWS))}")
    if roughness != "none" and base == "linear":
        raise CaseError("law.roughness", "roughness composes with the elastic bases (hertz, tatara), not 'linear'")
    parameters = {key: float(table.get(key, PARAMETER_FIELDS[key].default))
                  for key in sorted(law_parameter_names(base, roughness))}
    return ContactLaw(base=base, young_pa=float(young_pa), poisson=float(poisson),
                      lateral_extension=lateral, lateral_extension_source=source, lateral_extension_onset=onset,
                      roughness=roughness,
                      parameters=parameters)


def law_parameter_names(base: str, roughness: str) -> set[str]:
    """Names of the ``[law]`` keys that the chosen base and roughness use."""
    return set(_BASE_PARAMETERS.get(base, ())) | set(_ROUGHNESS_PARAMETERS.get(roughness, ()))


def law_fields() -> dict[str, Field]:
    """Schema of the case ``[law]`` table."""
    return {
        "base": Field(str, "hertz", "-", "Smooth base law of every contact.", choices=tuple(BASE_LAWS)),
        "lateral_extension": Field(bool, False, "-",
                                   "Add Tatara's lateral extension (Poisson effect) of each grain to its overlaps."),
        "lateral_extension_source": Field(str, "equation_6_1", "-",
                                          "Where U(F, nu) comes from: Tatara's closed form (equation_6_1, the paper's "
                                          "Eq. 6.1) or this package's FEM (fem: reference/fem_package table).",
                                          choices=("equation_6_1", "fem")),
        "lateral_extension_onset": Field(str, "contact", "-",
                                         "How a contact that closes inside a neighbour's bulge (offset L > overlap u) "
                                         "sees it: contact: the whole L from the first touch (the force jumps to f(L) "
                                         "at u = 0); phased: min(L, u), F = f(2u) until u = L (continuous). Random "
                                         "packings at nu = 0.49 and damping 0.2 settle only with phased "
                                         "(analysis.contact.lateral_extension.onset_offset).",
                                         choices=LATERAL_EXTENSION_ONSETS),
        "roughness": Field(str, "none", "-", "Surface-roughness model on top of the base law (rough_gt: "
                                             "Greenwood-Tripp 1967 numerical; rough_power: closed-form power law "
                                             "joined to the offset base law).",
                           choices=("none", *ROUGHNESS_LAWS)),
        **PARAMETER_FIELDS,
    }


def validate_law(config: dict[str, Any]) -> None:
    """Cross-field checks of a validated case's ``[law]`` table (raises :class:`CaseError`)."""
    law = config["law"]
    if law["lateral_extension"] and law["base"] == "linear":
        raise CaseError("law.lateral_extension", "is defined for the elastic bases (hertz, tatara), not 'linear'")
    if law.get("roughness", "none") != "none" and law["base"] == "linear":
        raise CaseError("law.roughness", "composes with the elastic bases (hertz, tatara), not 'linear'")
    radius = config.get("packing", {}).get("radius_m")
    if law.get("roughness", "none") != "none" and radius is not None:
        sigma = law.get("rms_roughness_m", PARAMETER_FIELDS["rms_roughness_m"].default)
        if not sigma < 0.01 * radius:
            raise CaseError("law.rms_roughness_m", f"must be < 1 % of packing.radius_m ({radius:g} m) for a thin "
                                                   f"rough layer, got {sigma:g} m")
    if law.get("roughness") == "rough_gt":
        sigma = law.get("rms_roughness_m", PARAMETER_FIELDS["rms_roughness_m"].default)
        beta = law.get("asperity_radius_m", PARAMETER_FIELDS["asperity_radius_m"].default)
        if not sigma < beta:
            raise CaseError("law.asperity_radius_m", f"must exceed law.rms_roughness_m ({sigma:g} m): "
                                                     f"Greenwood-Williamson asperities are blunt, got {beta:g} m")
        if radius is not None:
            product = law.get("asperity_density_product", PARAMETER_FIELDS["asperity_density_product"].default)
            low, high = rough_gt.LAMBDA_RANGE
            lams = [float(rough_gt.gt_parameter(radius, partner, sigma, beta, product)) for partner in (np.inf, radius)]
            if not all(low <= lam <= high for lam in lams):
                raise CaseError("law.asperity_density_product",
                                f"gives the Greenwood-Tripp parameter lambda = (4/3) eta sigma sqrt(beta R*) = "
                                f"{min(lams):.3g}..{max(lams):.3g}, outside the tested range [{low:g}, {high:g}]")
