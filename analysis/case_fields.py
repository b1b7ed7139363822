"""The schema of a case file: every section's fields (type, unit, default per packing category, description,
check), the setting profiles that choose the defaults, and the generated schema page (docs/case_schema.md).

Validation, presets and sweeps are in :mod:`analysis.cases`; this module only says what a case may hold.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from analysis import case_limits
from analysis import packing as packing_section
from analysis.contact import law as contact_law
from analysis.packing_kinds import packing_kind
from analysis.schema import REQUIRED, Field, describe, in_interval, positive

MAX_NAME_LENGTH = 64
RESULTS_ROOT = Path(__file__).resolve().parents[1] / "results"
# Fields a sweep may not vary: they name files or folders, select the executable or hold tables.
UNSWEEPABLE = ("case.name", "case.description", "case.preset", "outputs.directory", "numerics.precision",
               "loading.ranges", "packing.kind")


RESERVED_NAMES = ("report", "logs", "analytic_uniaxial")  # folders of results/ that are not cases


def _case_name(value: str) -> str | None:
    if not value or len(value) > MAX_NAME_LENGTH or not all(c.isascii() and (c.isalnum() or c in "_-") for c in value):
        return f"must be 1-{MAX_NAME_LENGTH} ASCII letters, digits, '_' or '-'"
    if value in RESERVED_NAMES:
        return f"{value!r} is a folder of results/ of its own; choose another name"
    return None


def results_directory_error(value: str) -> str | None:
    """outputs.directory: a relative folder that resolves inside results/ (nothing is written elsewhere)."""
    parts = Path(value).parts
    if not value or Path(value).is_absolute() or ".." in parts or not all(_case_name(part) is None for part in parts):
        return "must be a relative folder of letters, digits, '_' or '-' inside results/ (e.g. 'results/mine')"
    resolved = (RESULTS_ROOT.parent / value).resolve()
    if resolved != RESULTS_ROOT.resolve() and RESULTS_ROOT.resolve() not in resolved.parents:
        return f"must lie inside results/ (it resolves to {resolved})"
    return None


CASE_FIELDS: dict[str, Field] = {
    "name": Field(str, REQUIRED, "-", "Case name; results go to <outputs.directory>/<name>/.", check=_case_name),
    "description": Field(str, "", "-", "Free text: what the case is for."),
    "preset": Field(str, "", "-", "Numerics preset from cases/presets/ (fast, default, reference), by name: its "
                                  "values for the case's packing category are defaults that the case's own fields "
                                  "override. Empty: none."),
}

MATERIAL_FIELDS: dict[str, Field] = {
    "shear_modulus_pa": Field(float, 29.0e9, "Pa",
                              "Grain shear modulus G, held fixed while nu varies (E = 2G(1+nu)); "
                              "Constandinou & Hanley 2022's wall displacements need G fixed. Plausible solids: "
                              "1 MPa to 10 TPa.", check=in_interval(1e6, 1e13)),
    "poisson_ratio": Field(float, 0.2, "-", "Grain Poisson's ratio nu.", check=in_interval(0.0, 0.5)),
    "density_kg_m3": Field(float, 2600.0, "kg/m^3", "Grain density (sets DEM masses, not statics); 10 to "
                                                    "100 000 kg/m^3.", check=in_interval(10.0, 1e5)),
}

LOADING_FIELDS: dict[str, Field] = {
    "ranges": Field(list, [{"sigma_min_pa": 1.0e5, "sigma_max_pa": 1.0e8, "n_levels": 31},
                           {"sigma_min_pa": 5.0e7, "sigma_max_pa": 2.0e8, "n_levels": 31}], "-",
                    "Stress ranges, each {sigma_min_pa, sigma_max_pa, n_levels}: levels log-spaced, "
                    "endpoints included; an exponent n is fitted per range."),
    "probe_relative_size": Field(float, 1.0e-3, "-",
                                 "Probe size Delta: K0 from equilibria at sigma'(1 - Delta) and sigma'(1 + Delta). "
                                 "Random packings use a larger probe: a small one is dominated by the equilibrium "
                                 "tolerances.", check=in_interval(1e-12, 0.5), profile_defaults={"random": 1.0e-2}),
    "modulus": Field(str, "probes", "-",
                     "How a level's K0 (bulk_modulus_pa) and G0 (shear_modulus_pa, assemblies) are measured. "
                     "stiffness_matrix: tangent moduli of the contact network at the level's one equilibrium "
                     "(analysis.stiffness_matrix; K0 the equal-stress modulus that per-wall servo probes converge "
                     "to, G0 the mean of the three deviatoric moduli). probes: the secant K0 of equilibria at "
                     "sigma'(1 -+ Delta), three equilibria a level (G0 from packing.shear_probe). The tangent moduli "
                     "are recorded either way (linear_* columns); the probes' in probe_* where they run.",
                     choices=("stiffness_matrix", "probes"),
                     profile_defaults={"lattice": "stiffness_matrix", "random": "stiffness_matrix"}),
    "sliding_contacts": Field(str, "slip", "-",
                              "Frictional assemblies, stiffness-matrix moduli: contacts at the Coulomb limit. slip: "
                              "each loading direction on its own branch (limit contacts keep sliding where the "
                              "increment loads them; analysis.stiffness_sliding), K0 the isotropic-stress loading "
                              "modulus and G0 the mean of the +- deviatoric ones, what a symmetric +-gamma probe "
                              "converges to. stick: every contact elastic, the stiffness just after a load "
                              "reversal (an upper bound).", choices=("slip", "stick"), applies_to=("lattice", "random")),
    "probe_cross_check": Field(bool, False, "-",
                               "With modulus = stiffness_matrix: run the K0 probes at every level as well, as a "
                               "cross-check (probe_bulk_modulus_pa; three equilibria a level instead of one). "
                               "Always on with modulus = probes."),
}

RANGE_FIELDS: dict[str, Field] = {
    "sigma_min_pa": Field(float, REQUIRED, "Pa", "Lowest effective confining stress of the range (1 Pa-100 GPa).",
                          check=in_interval(1.0, 1e11)),
    "sigma_max_pa": Field(float, REQUIRED, "Pa", "Highest effective confining stress of the range (1 Pa-100 GPa).",
                          check=in_interval(1.0, 1e11)),
    "n_levels": Field(int, REQUIRED, "-", f"Number of log-spaced stress levels ({case_limits.MIN_LEVELS}-"
                                          f"{case_limits.MAX_LEVELS}: a fitted exponent with an error needs three).",
                      check=case_limits.check_levels),
}

NUMERICS_FIELDS: dict[str, Field] = {
    "residual_tolerance": Field(float, 1.0e-9, "-",
                                "Equilibrium test: max relative wall-stress residual (and law residual).",
                                check=in_interval(1e-15, 0.1),
                                profile_defaults={"lattice": 1.0e-10, "lattice+roughness": 1.0e-8, "random": 1.0e-4}),
    "damping": Field(float, 0.0, "-", "NewtonIntegrator non-viscous damping of the grains. Statics do not depend "
                                      "on it; assemblies settle sooner at moderate damping than at heavy damping, "
                                      "which slows the rearrangements that densify them.",
                     check=in_interval(0.0, 1.0), profile_defaults={"lattice": 0.3, "random": 0.2}),
    "timestep_factor": Field(float, 0.5, "-", "Time step as a fraction of the critical step sqrt(m/k).",
                             check=in_interval(1e-6, 1.0, closed_high=True)),
    "check_interval": Field(int, 10, "steps", "Steps between equilibrium (and law) checks; also the law-update "
                                              "interval of custom laws.",
                            check=lambda v: None if 1 <= v <= 100_000 else "must be in [1, 100000]",
                            profile_defaults={"random": 50}),
    "max_steps_per_level": Field(int, 1_000_000, "steps", "Give up (error) if a level does not converge.",
                                 check=lambda v: None if 1 <= v <= 100_000_000 else "must be in [1, 1e8]",
                                 profile_defaults={"random": 400_000}),
    "servo_max_velocity_m_s": Field(float, 1.0, "m/s", "Cap on wall speed in the stress servo.", check=positive),
    "servo_stress_damping": Field(float, 0.95, "-",
                                  "TriaxialStressController.stressDamping: the servo moves a wall by (1 - this) of "
                                  "the stiffness-predicted step (plus 0.8 of its last step). One grain: used as it "
                                  "is (YADE's 0.25 drives steep laws into a limit cycle there). Assemblies: the "
                                  "value for Hertz-like laws, raised for steeper ones so the servo's gain stays "
                                  "the same (yade_scripts.scene.servo_stress_damping).",
                                  check=in_interval(0.0, 1.0), profile_defaults={"lattice": 0.25, "random": 0.25}),
    "modulus_uncertainty_warning": Field(float, 1.0e-4, "-",
                                         "Warn when a level's K0 rounding/law-residual bound (analysis.probes) "
                                         "exceeds this; suggests a higher-precision build.",
                                         check=in_interval(0.0, 1.0)),
    "lateral_extension_tangent": Field(str, "pair", "-",
                                       "Lateral-extension laws in assemblies: the tangent a contact carries between law "
                                       "updates (the recorded equilibria impose the coupled law exactly either way). "
                                       "pair: the pair law's dF/d(overlap); proportional_loading: k/(1 - k L/F), the "
                                       "offsets following the forces (lateral_extension.proportional_loading_tangent): "
                                       "converges more reliably near the stress floor, at a higher cost per level "
                                       "(benchmarks/results/packing_performance_notes.md).",
                                       choices=("pair", "proportional_loading"), applies_to=("lattice", "random")),
    "light_contact_ratio": Field(float, 0.0, "-",
                                 "Lateral-extension laws in random packings: contacts whose offset L exceeds this "
                                 "fraction of their geometric overlap u get the coupled law f(u + L) re-imposed every "
                                 "step between law updates, L following their grains' other forces (their "
                                 "two-constant form falls behind the law and feeds a vibration that stalls levels "
                                 "above ~30 MPa at damping 0.2; yade_scripts.law_adapter). 0: never (the default). "
                                 "With law.lateral_extension_onset = 'phased', 0.2 lets N = 100 and 300 packings at "
                                 "nu = 0.49 and damping 0.2 settle every level to 200 MPa "
                                 "(benchmarks/results/packing_performance_notes.md).",
                                 check=in_interval(0.0, 1.0e3), applies_to=("random",)),
    "light_contact_period": Field(int, 1, "steps",
                                  "Steps between runs of the light-contact hook (numerics.light_contact_ratio > 0): "
                                  "the PyRunner's iterPeriod. 1: the light contacts get the coupled law every step "
                                  "(the default, what the YADE coupling check holds to 5e-6); larger values refit "
                                  "them less often to save the hook's Python cost, the contacts keeping their "
                                  "two-constant form in between (benchmarks/results/packing_performance_notes.md).",
                                  check=lambda v: None if 1 <= v <= 1000 else "must be in [1, 1000]",
                                  applies_to=("random",)),
    "level_approach": Field(str, "servo", "-",
                            "Random packings: how a level's equilibrium is reached from the last one. "
                            "servo: the wall servo or the cell's controller alone (strain_jump: walls only). strain_jump: first the walls' and grains' motion that the last "
                            "level's stiffness matrix predicts (yade_scripts.level_approach), then the same servo "
                            "and acceptance test: a third of the steps (N = 1000, 30 deg, 0.1-100 MPa: 160 against "
                            "455 a level, the curve's CPU time 18 s against 25 s; K0 within 0.07 %, G0 within 0.4 % "
                            "of the servo's; benchmarks/results/level_cost_notes.md). Checked for stock Hertz only; "
                            "without moduli (lateral extension that fails, shear probes, probes) a level uses the "
                            "servo. enthalpy_minimisation (frictionless Hertz, walls or periodic cell): first the "
                            "minimum of the packing's Hertz enthalpy at the level's stress nearest the last level "
                            "(yade_scripts.enthalpy_states), then the same acceptance test: no creep near jamming.",
                            choices=("servo", "strain_jump", "enthalpy_minimisation"), applies_to=("random",)),
    "precision": Field(str, "double", "-", "YADE build to run: yade (double), yade-longdouble, yade-float128, "
                                           "yade-mpfr150.", choices=("double", "longdouble", "float128", "mpfr150")),
}

OUTPUTS_FIELDS: dict[str, Field] = {
    "directory": Field(str, "results", "-", "Where results go, relative to the repository root; must lie inside "
                                            "results/.", check=results_directory_error),
    "vtk_levels": Field(str, "none", "-", "Assemblies: write the packing's state for ParaView at recorded levels with "
                                          "YADE's VTKRecorder (spheres and interactions with their normal forces "
                                          "as one multiblock set, the walls as boxes) into <run_id>.vtk/ beside the "
                                          "run's table: 'none', 'first_last' (the lowest and highest level of "
                                          "each range) or 'all'.", choices=("none", "first_last", "all")),
}


YADE_EXECUTABLES = {"double": "yade", "longdouble": "yade-longdouble", "float128": "yade-float128",
                    "mpfr150": "yade-mpfr150"}


def schema() -> dict[str, dict[str, Field]]:
    """Every section of a case and its fields; the law section comes from :mod:`analysis.contact.law`."""
    return {
        "case": CASE_FIELDS,
        "material": MATERIAL_FIELDS,
        "packing": packing_section.packing_fields(),
        "law": contact_law.law_fields(),
        "loading": LOADING_FIELDS,
        "numerics": NUMERICS_FIELDS,
        "outputs": OUTPUTS_FIELDS,
    }


def case_profiles(packing_table: Mapping[str, Any], law_table: Mapping[str, Any]) -> tuple[str, ...]:
    """The setting profiles of a case, general to specific: its packing category, then the category with each law
    feature that needs other numerics (``random+custom_law``, ``random+roughness``, ``random+lateral_extension``)."""
    category = packing_kind(packing_table["kind"]).category
    features = []
    if law_table["base"] != "hertz" or law_table["roughness"] != "none" or law_table["lateral_extension"]:
        features.append("custom_law")
    if law_table["roughness"] != "none":
        features.append("roughness")
    if law_table["lateral_extension"]:
        features.append("lateral_extension")
    return (category, *(f"{category}+{feature}" for feature in features))


# The columns of docs/case_schema.md: each packing category with the law features that change its defaults.
SCHEMA_COLUMNS = {
    "single grain": ("single_grain",),
    "lattice": ("lattice", "lattice+roughness"),
    "random packing": ("random", "random+custom_law", "random+lateral_extension"),
}


def schema_document() -> str:
    """docs/case_schema.md: every field of a case file with its type, unit, defaults per category and description."""
    return ("# Case schema\n\nGenerated by `/usr/bin/python3 -m analysis.cases --schema > docs/case_schema.md` "
            "(a test checks it is current). `loading.ranges` entries each take `sigma_min_pa`, `sigma_max_pa` [Pa] "
            "and `n_levels`. A `[sweep]` table maps `\"section.key\"` to a list of values; each combination is "
            "one run. Defaults depend on the packing category; `+custom_law` (any law but stock Hertz), "
            "`+roughness` and `+lateral_extension` name the law features that change them. `n/a`: the field "
            "does not apply (setting it is an error).\n\n" + describe(schema(), SCHEMA_COLUMNS))
