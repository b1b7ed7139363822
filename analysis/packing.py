"""The case's ``[packing]`` section: its schema, cross-field checks, grain count and table label.

Kinds (``packing.kind``):

* ``single_grain``  one sphere touching the six walls (Constandinou & Hanley 2022).
* ``simple_cubic``  k x k x k equal spheres on a cubic lattice of spacing 2R, each touching its six
                    neighbours; the outer layer touches the walls (k = ``lattice_cells``).
* ``fcc``           face-centred cubic lattice of equal spheres, m x m x m conventional cells of side
                    a = 2 sqrt(2) R with the cube faces against the walls (m = ``lattice_cells``);
                    N = ((2m + 1)^3 + 1) / 2 spheres, 12 contacts in the bulk.
* ``random``        ``n_grains`` spheres from YADE's ``makeCloud`` (seeded), compacted by the six
                    servo walls to ``preparation_stress_pa`` with ``preparation_friction_deg``, then
                    switched to the test friction ``friction_deg``. Radii: ``size_distribution`` =
                    ``mono`` (all R), ``uniform`` (R (1 +- radius_spread), makeCloud's rRelFuzz) or
                    ``graded`` (the sand-like mass grading :data:`GRADED_PSD` scaled to mean radius R).

Boundaries (``packing.boundary``, lattices and random packings): ``walls`` (the default: six rigid frictionless
servo walls) or ``periodic`` (YADE's periodic ``Cell`` under its stress controller, no walls: the bulk material,
without the wall layers that soften small walled packings). A periodic lattice is one lattice period per cell
(``lattice_cells`` periods per edge, no wall contacts), a random packing a makeCloud gas in the cell compacted by
radius growth in the fixed cell or by minimising its enthalpy (``compaction``; :mod:`yade_scripts.cell`).

The traits of each kind are in :mod:`analysis.packing_kinds`; fabric statistics in :mod:`analysis.fabric`.
"""
from __future__ import annotations

from typing import Any

from analysis.packing_kinds import BOUNDARIES, KINDS, SIZE_DISTRIBUTION_WORDS, packing_kind
from analysis.schema import CaseError, Field, in_interval, non_negative, positive

SIZE_DISTRIBUTIONS = tuple(SIZE_DISTRIBUTION_WORDS)

# Smallest periodic lattices: YADE's periodic collider and PeriTriaxController need a cell side above 2.1 x the
# largest grain's bounding box (2R plus the collider's sweep distance): simple cubic k >= 3 (6R), fcc m >= 2 (5.7R).
MIN_PERIODIC_CELLS = {"simple_cubic": 3, "fcc": 2}

# Sand-like grading by mass (a uniformly graded medium sand, Cu = D60/D10 ~ 1.9): diameters relative to
# the mean diameter, and cumulative mass fraction passing. makeCloud takes sieve diameters (psdSizes) and
# cumulative fractions (psdCumm); with distributeMass=True the fractions are by mass, as a sieve curve is.
GRADED_PSD = {"relative_diameters": (0.5, 0.7, 0.85, 1.0, 1.2, 1.5),
              "cumulative_mass": (0.0, 0.10, 0.30, 0.55, 0.85, 1.0)}

# Extra level-table columns written for packings (after records.LEVEL_COLUMNS), with their units.
PACKING_COLUMNS: dict[str, str] = {
    "n_grains": "-",
    "porosity": "-",
    "coordination_number": "-",
    "rattler_fraction": "-",
    "wall_contact_fraction": "-",
    "n_contacts": "-",
    "mean_contact_force_n": "N",
    "contact_force_cov": "-",
    "max_contact_force_ratio": "-",
    "unbalanced_force": "-",
    "love_weber_stress_pa": "Pa",
    "love_weber_rel_diff": "-",
    "emt_bulk_modulus_pa": "Pa",
    "emt_affine_bulk_modulus_pa": "Pa",
    "shear_modulus_pa": "Pa",  # G0 by loading.modulus: the matrix's mean deviatoric modulus, or the shear probe
    "probe_shear_modulus_pa": "Pa",  # G_xy of the deviatoric probes (packing.shear_probe), NaN where they did not run
    "linear_shear_modulus_xy_pa": "Pa",  # the matrix's G_xy: eps_xx = -eps_yy, z walls held, as the shear probes
    "linear_contacts_at_limit": "-",  # grain contacts at the Coulomb limit |T| = mu f (loading.sliding_contacts)
    "emt_shear_modulus_pa": "Pa",
    "shear_probe_strain": "-",
    "wall_stress_anisotropy": "-",
    "timestep_s": "s",  # O.dt at the level's equilibrium: GlobalStiffnessTimeStepper's, it follows the stiffness
    "probe_half_modulus_mismatch": "-",  # |K_upper - K_lower| / K0 of the recorded probes (loading.probe_level)
    "probe_repeats": "-",  # probe sets discarded at this level because the packing rearranged inside them
}


def packing_fields() -> dict[str, Field]:
    """Schema of the case ``[packing]`` table."""
    return {
        "kind": Field(str, "single_grain", "-", "Packing inside the six rigid walls (see analysis/packing.py).",
                      choices=KINDS),
        "boundary": Field(str, "walls", "-", "Lattices and random packings: six rigid servo walls (walls) or YADE's "
                                             "periodic cell under its stress controller, no walls (periodic).",
                          choices=BOUNDARIES, applies_to=("lattice", "random")),
        "radius_m": Field(float, 1.0e-3, "m", "Grain radius R (mean radius for polydisperse packings); 0.1 um to "
                                              "1 m.", check=in_interval(1e-7, 1.0, closed_high=True)),
        "lattice_cells": Field(int, 4, "-", "Lattices: spheres per edge k (simple_cubic, N = k^3) or conventional "
                                            "cells per edge m (fcc, N = ((2m+1)^3+1)/2).",
                               check=lambda v: None if 1 <= v <= 40 else "must be in [1, 40]", applies_to=("lattice",)),
        "n_grains": Field(int, 1000, "-", "Random packings: number of spheres N.",
                          check=lambda v: None if 2 <= v <= 100_000 else "must be in [2, 100000]", applies_to=("random",)),
        "size_distribution": Field(str, "mono", "-", "Random packings: radii all R (mono), uniform in "
                                                     "R(1 +- radius_spread) (uniform), or the sand-like "
                                                     "GRADED_PSD (graded).", choices=SIZE_DISTRIBUTIONS, applies_to=("random",)),
        "radius_spread": Field(float, 0.2, "-", "Uniform size distribution: relative half-width z of the radii.",
                               check=in_interval(0.0, 0.9), applies_to=("random",)),
        "seed": Field(int, 1, "-", "Random packings: makeCloud seed (same seed, same packing).",
                      check=lambda v: None if 1 <= v <= 2 ** 31 - 1 else
                      "must be in [1, 2147483647] (YADE treats <= 0 as 'from the clock'; makeCloud overflows at 2^31)",
                      applies_to=("random",)),
        "replica": Field(int, 0, "-", "Random packings: 0 is the seed's prepared packing as it is; r >= 1 the "
                                      "same packing with every grain centre moved by a small random vector "
                                      "(analysis/replicas.py, its own generator seeded by r) before the first "
                                      "level. Replicas of one seed measure the scatter of the loading path that "
                                      "pairing by seed cannot remove; the report's seed statistics use replica 0.",
                         check=lambda v: None if 0 <= v <= 10 ** 6 else "must be in [0, 1000000]",
                         applies_to=("random",)),
        "initial_solid_fraction": Field(float, 0.25, "-", "Random packings: solid fraction of the makeCloud gas "
                                                          "the walls start from.", check=in_interval(0.01, 0.45), applies_to=("random",)),
        "preparation_stress_pa": Field(float, 0.0, "Pa", "Random packings: stress of the compaction stage; 0 means "
                                                         "the lowest stress level of the case.", check=non_negative, applies_to=("random",)),
        "preparation_friction_deg": Field(float, 0.0, "deg", "Inter-grain friction angle while compacting (0 gives "
                                                             "the densest state, larger values looser ones).",
                                          check=in_interval(0.0, 90.0), applies_to=("random",)),
        "friction_deg": Field(float, 0.0, "deg", "Inter-grain friction angle of the test (walls stay frictionless). "
                                                 "> 0 adds Mindlin tangential stiffness and free rotations.",
                              check=in_interval(0.0, 90.0), applies_to=("lattice", "random")),
        "compaction": Field(str, "growth", "-", "Random packings: compact the gas by radius growth in the fixed box "
                                                "(then rescaled to R), by the servo walls, or (frictionless Hertz "
                                                "preparation) by minimising its enthalpy over the positions and the "
                                                "walls or the cell's shape (enthalpy_minimisation: a stable jammed "
                                                "state without the creep near jamming).",
                            choices=("growth", "walls", "enthalpy_minimisation"), applies_to=("random",)),
        "preparation_law": Field(str, "hertz", "-", "Random packings: contact law while the gas is compacted: "
                                                   "'hertz' (every law then starts from the same packing of a "
                                                   "given seed and N, so exponents of different laws compare "
                                                   "pairwise, without the sample-to-sample scatter) or 'case' "
                                                   "(the case's own law from the start).",
                                 choices=("hertz", "case"), applies_to=("random",)),
        "unbalanced_force_tolerance": Field(float, 1.0e-4, "-", "Assemblies: equilibrium also needs YADE's "
                                                                "unbalancedForce below this. Laws updated every "
                                                                "check_interval steps leave a floor: near 1e-7 for a "
                                                                "rough law in a lattice, near 1e-3 for lateral "
                                                                "extension in a random packing at 100 MPa.",
                                            check=in_interval(1e-14, 1.0), applies_to=("lattice", "random"), profile_defaults={"lattice": 1.0e-10, "lattice+roughness": 1.0e-6, "random": 1.0e-3, "random+lateral_extension": 3.0e-3}),
        "law_residual_tolerance": Field(float, 0.0, "-", "Assemblies: tolerance of the equilibrium test's "
                                                         "force-weighted law residual sum|F_yade - F_law| / sum F_law; "
                                                         "0 means numerics.residual_tolerance. Random packings "
                                                         "with custom laws need a looser one: contacts keep forming "
                                                         "and a new contact carries YADE's Hertz until the next "
                                                         "law update.", check=in_interval(0.0, 1.0), applies_to=("lattice", "random"), profile_defaults={"random": 1.0e-2, "random+custom_law": 1.0e-3}),
        "probe_repeat_tolerance": Field(float, 0.1, "-", "Assemblies: repeat a level's K0 probes (at most "
                                                        "twice) when the moduli of the probe's lower and upper "
                                                        "halves differ by more than this fraction of K0 beyond "
                                                        "what the tolerances allow: the packing rearranged "
                                                        "inside the probe (an elastic response differs by "
                                                        "~n x probe size). 0: never repeat.",
                                        check=in_interval(0.0, 10.0), applies_to=("lattice", "random")),
        "density_scaling": Field(bool, False, "-", "Random packings: GlobalStiffnessTimeStepper with density "
                                                   "scaling (masses do not enter the statics). Off by default: "
                                                   "YADE 2023.02 gives a grain without contacts (a rattler) a "
                                                   "near-zero mass, which is unstable when it is hit.", applies_to=("random",)),
        "shear_probe": Field(bool, False, "-", "Also measure G0 by deviatoric strain probes eps_xx = -eps_yy "
                                               "(walls held) at every level.", applies_to=("lattice", "random")),
        "shear_probe_strain": Field(float, 1.0e-5, "-", "Deviatoric probe size: eps_xx = -eps_yy = +-this.",
                                    check=in_interval(1e-12, 1e-2), applies_to=("lattice", "random")),
    }


def validate_packing(config: dict[str, Any]) -> None:
    """Cross-field checks of a validated case's ``[packing]`` table (raises CaseError)."""
    packing = config["packing"]
    kind = packing["kind"]
    traits = packing_kind(kind)
    if not traits.is_random and packing["size_distribution"] != "mono":
        raise CaseError("packing.size_distribution", f"only random packings can be polydisperse; "
                                                     f"a {kind} lattice needs identical spheres ('mono')")
    if not traits.is_random and packing["preparation_friction_deg"] > 0:
        raise CaseError("packing.preparation_friction_deg", f"a {kind} packing is built on its lattice, "
                                                            "not compacted: leave it 0")
    if not traits.is_assembly and packing["shear_probe"]:
        raise CaseError("packing.shear_probe", "one grain between frictionless walls has no shear stiffness")
    if kind == "simple_cubic" and packing["lattice_cells"] > 20:
        raise CaseError("packing.lattice_cells", "simple_cubic supports k <= 20 (8000 spheres)")
    if kind == "fcc" and packing["lattice_cells"] > 12:
        raise CaseError("packing.lattice_cells", "fcc supports m <= 12 (7813 spheres)")
    if packing["boundary"] == "periodic":
        _validate_periodic(config)
    if packing["compaction"] == "enthalpy_minimisation" or config["numerics"]["level_approach"] == \
            "enthalpy_minimisation":
        _validate_minimisation(config)
    if traits.is_random:
        lowest = min(r["sigma_min_pa"] for r in config["loading"]["ranges"])
        if packing["preparation_stress_pa"] > lowest:
            raise CaseError("packing.preparation_stress_pa",
                            f"{packing['preparation_stress_pa']:g} Pa exceeds the lowest stress level "
                            f"({lowest:g} Pa): the first levels would be unloading")
        if packing["size_distribution"] == "uniform" and packing["radius_spread"] <= 0:
            raise CaseError("packing.radius_spread", "must be > 0 for size_distribution = 'uniform' (use 'mono')")


def _validate_periodic(config: dict[str, Any]) -> None:
    """What a periodic cell cannot do yet, each with one clear error (raises CaseError)."""
    packing = config["packing"]
    kind = packing["kind"]
    if kind in MIN_PERIODIC_CELLS and packing["lattice_cells"] < MIN_PERIODIC_CELLS[kind]:
        raise CaseError("packing.lattice_cells", f"a periodic {kind} cell needs lattice_cells >= "
                                                 f"{MIN_PERIODIC_CELLS[kind]}: YADE's periodic collider needs a cell "
                                                 "side above 2.1 x a grain's bounding box")
    if packing["shear_probe"]:
        raise CaseError("packing.shear_probe", "the deviatoric probes move walls; a periodic cell has none (its G0 "
                                               "comes from the stiffness matrix)")
    if packing_kind(kind).is_random and packing["compaction"] == "walls":
        raise CaseError("packing.compaction", "a periodic cell has no walls: compact it by radius growth in the "
                                              "fixed cell ('growth') or 'enthalpy_minimisation'")
    if packing["friction_deg"] > 0 and config["loading"]["sliding_contacts"] != "stick":
        raise CaseError("loading.sliding_contacts", "the periodic stiffness matrix treats every frictional contact "
                                                    "as sticking: set 'stick'")


def _validate_minimisation(config: dict[str, Any]) -> None:
    """The enthalpy minimisation (:mod:`analysis.enthalpy_minimisation`) knows one law, frictionless Hertz: for the
    preparation that of the gas, for the level approach the case's (raises CaseError)."""
    packing, law = config["packing"], config["law"]
    stock_hertz = law.get("base", "hertz") == "hertz" and law.get("roughness", "none") == "none" \
        and not law.get("lateral_extension", False)
    if config["numerics"]["level_approach"] == "enthalpy_minimisation":
        if not stock_hertz:
            raise CaseError("numerics.level_approach", "'enthalpy_minimisation' minimises the Hertz energy: the "
                                                       "case's law must be law.base = 'hertz' without roughness or "
                                                       "lateral extension")
        if packing["friction_deg"] > 0:
            raise CaseError("numerics.level_approach", "'enthalpy_minimisation' is frictionless: a frictional "
                                                       "packing's state depends on its path, not only its stress")
    if packing["compaction"] != "enthalpy_minimisation":
        return
    if packing["preparation_friction_deg"] > 0:
        raise CaseError("packing.preparation_friction_deg", "'enthalpy_minimisation' prepares frictionless "
                                                            "packings: leave it 0")
    if packing["preparation_law"] == "case" and not stock_hertz:
        raise CaseError("packing.preparation_law", "'enthalpy_minimisation' minimises the Hertz energy: set "
                                                   "'hertz' (the case's law takes over after the preparation)")


def grain_count(packing: dict[str, Any]) -> int:
    kind = packing["kind"]
    if kind == "single_grain":
        return 1
    if kind == "simple_cubic":
        return packing["lattice_cells"] ** 3
    if kind == "fcc" and packing.get("boundary", "walls") == "periodic":
        return 4 * packing["lattice_cells"] ** 3  # one period: 4 sites per conventional cell
    if kind == "fcc":
        return ((2 * packing["lattice_cells"] + 1) ** 3 + 1) // 2
    return packing["n_grains"]


def packing_label(config: dict[str, Any]) -> str:
    """The ``packing`` column of result tables, e.g. ``single_grain``, ``simple_cubic_k4_N64``,
    ``fcc_m2_N63``, ``random_mono_N1000``, ``random_poly_N1000`` (uniform), ``random_graded_N1000``;
    ``_f30`` is appended for a test friction angle of 30 degrees, ``_periodic`` for a periodic cell."""
    packing = config["packing"]
    kind = packing["kind"]
    if kind == "single_grain":
        return "single_grain"
    count = grain_count(packing)
    if kind == "simple_cubic":
        label = f"simple_cubic_k{packing['lattice_cells']}_N{count}"
    elif kind == "fcc":
        label = f"fcc_m{packing['lattice_cells']}_N{count}"
    else:
        label = f"random_{SIZE_DISTRIBUTION_WORDS[packing['size_distribution']]}_N{count}"
    if packing["friction_deg"] > 0:
        label += f"_f{packing['friction_deg']:g}"
    if packing.get("boundary", "walls") == "periodic":
        label += "_periodic"
    return label
