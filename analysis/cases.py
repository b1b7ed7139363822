"""Case files: reading, validation against the schema (:mod:`analysis.case_fields`), presets and sweeps.

    python3 -m analysis.cases CASE.toml ...   validate a study and say what it will do (exit 2: invalid)
    python3 -m analysis.cases --schema        print the schema page (docs/case_schema.md)

A ``[sweep]`` table expands one file into several runs, e.g. ``[sweep] "material.poisson_ratio" = [0.01, 0.2]``.

Some defaults depend on the packing's category (single grain, lattice, random packing;
:mod:`analysis.packing_kinds`): the packing section is validated first and the other sections then
take the defaults of its category. Downstream code reads a run's sections as frozen dataclasses
(``run.numerics.check_interval``); ``run.config`` is the same case as plain data, for sidecars.

``CASE_SCHEMA_VERSION`` numbers the layout of a validated case as sidecars record it;
:func:`upgrade_case` reads the older layouts.
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import itertools
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from analysis import case_limits, case_reading, cost_estimate, run_ids
from analysis import packing as packing_section
from analysis.case_account import describe_case
from analysis.case_fields import (CASE_FIELDS, RANGE_FIELDS, UNSWEEPABLE, YADE_EXECUTABLES, case_profiles, schema,
                                  results_directory_error, schema_document)
from analysis.contact import hertz
from analysis.contact import law as contact_law
from analysis.packing_kinds import packing_family, packing_kind
from analysis.schema import CaseError, Field, validate_section, validate_value

LATERAL_EXTENSION_KEYS = ("lateral_extension_source", "lateral_extension_onset")  # only with lateral_extension
CASE_SCHEMA_VERSION = 3  # 2: one home per knob (numerics.damping, numerics.servo_stress_damping for every kind);
# 3: loading.modulus (assemblies default to the stiffness-matrix moduli; earlier runs measured probes)


@dataclass(frozen=True)
class StressRange:
    """One validated ``loading.ranges`` entry: levels log-spaced from sigma_min_pa to sigma_max_pa [Pa]."""

    sigma_min_pa: float
    sigma_max_pa: float
    n_levels: int

    def levels_pa(self) -> list[float]:
        return log_spaced_levels(self.sigma_min_pa, self.sigma_max_pa, self.n_levels)


def _section_type(section: str, fields: Mapping[str, Field]) -> type:
    """A frozen dataclass with one attribute per field of a schema section (its Python type from the schema)."""
    def python_type(kind: Any) -> Any:
        return kind if isinstance(kind, type) else Any

    name = "".join(word.title() for word in section.split("_")) + "Section"
    return dataclasses.make_dataclass(name, [(key, python_type(spec.kind)) for key, spec in fields.items()],
                                      frozen=True)


def _section_types() -> dict[str, type]:
    return {section: _section_type(section, fields) for section, fields in schema().items()}


SECTION_TYPES: dict[str, type] = _section_types()


class _TypedSection:
    """A section of a :class:`Run` read as its frozen dataclass (``run.numerics.check_interval``), built once from
    ``run.config`` and cached on the run."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, run: Any, owner: type | None = None) -> Any:
        if run is None:
            return self
        cached = run.__dict__.get(self.name)
        if cached is None:
            values = dict(run.config[self.name])
            if self.name == "loading":
                values["ranges"] = tuple(StressRange(**entry) for entry in values["ranges"])
            cached = SECTION_TYPES[self.name](**values)
            run.__dict__[self.name] = cached  # frozen dataclass: cache past __setattr__
        return cached


@dataclass(frozen=True)
class Run:
    """One fully resolved run of a case (after sweep expansion).

    ``config`` holds the validated case as plain data (what sidecars record and digests hash); the
    sections are read through the typed attributes, e.g. ``run.numerics.check_interval``.
    """

    run_id: str
    case_name: str
    config: dict[str, Any]
    source: str

    case = _TypedSection()
    material = _TypedSection()
    packing = _TypedSection()
    law = _TypedSection()  # the [law] table; the law itself: contact_law()
    loading = _TypedSection()
    numerics = _TypedSection()
    outputs = _TypedSection()

    @property
    def kind(self) -> Any:
        """The traits of the run's ``packing.kind`` (:class:`analysis.packing_kinds.PackingKind`)."""
        return packing_kind(self.packing.kind)

    @property
    def packing_family(self) -> str:
        """How reports group this run (:func:`analysis.packing_kinds.packing_family`)."""
        return packing_family(self.config["packing"])

    @property
    def young_modulus_pa(self) -> float:
        """E = 2G(1 + nu): the shear modulus is the material constant held fixed."""
        return float(hertz.young_modulus(self.material.shear_modulus_pa, self.material.poisson_ratio))

    def contact_law(self) -> contact_law.ContactLaw:
        return contact_law.make_law(self.config["law"], self.young_modulus_pa, self.material.poisson_ratio)

    @property
    def packing_label(self) -> str:
        """The ``packing`` column of result tables, e.g. ``single_grain``."""
        return packing_section.packing_label(self.config)

    def stress_ranges(self) -> tuple[StressRange, ...]:
        return self.loading.ranges

    @property
    def lowest_stress_pa(self) -> float:
        return min(stress_range.sigma_min_pa for stress_range in self.loading.ranges)

    @property
    def highest_stress_pa(self) -> float:
        return max(stress_range.sigma_max_pa for stress_range in self.loading.ranges)


def _check_law_keys(raw_law: Mapping[str, Any], law_table: Mapping[str, Any]) -> None:
    """A law parameter the chosen law does not use is an error, not silently ignored."""
    used = contact_law.law_parameter_names(law_table["base"], law_table["roughness"])
    for key in raw_law:
        if key in contact_law.PARAMETER_FIELDS and key not in used:
            raise CaseError(f"law.{key}", f"is not a parameter of base {law_table['base']!r} with roughness "
                                          f"{law_table['roughness']!r} (its parameters: {', '.join(sorted(used)) or 'none'})")
    for key in LATERAL_EXTENSION_KEYS:
        if key in raw_law and not law_table["lateral_extension"]:
            raise CaseError(f"law.{key}", "applies only with law.lateral_extension = true")


def _raw_table(raw: Mapping[str, Any], name: str) -> Any:
    return raw.get(name, {})


def validate_config(raw: dict[str, Any]) -> dict[str, Any]:
    """Validate a parsed case (without its sweep) and return it with every default filled in.

    The packing and law sections come first: the defaults of the others depend on the packing's category and
    on the law (:func:`case_profiles`); a field that does not apply to the category is an error.
    """
    sections = schema()
    unknown = sorted(set(raw) - set(sections) - {"sweep"})
    if unknown:
        raise CaseError(unknown[0], f"unknown section; allowed: {', '.join(sorted(sections))}, sweep")
    if "case" not in raw:
        raise CaseError("case", "section is required (with at least case.name)")
    packing_table = validate_section("packing", _raw_table(raw, "packing"), sections["packing"])
    category = packing_kind(packing_table["kind"]).category
    packing_table = validate_section("packing", _raw_table(raw, "packing"), sections["packing"], (category,))
    law_table = validate_section("law", _raw_table(raw, "law"), sections["law"], (category,))
    _check_law_keys(_raw_table(raw, "law"), law_table)
    profiles = case_profiles(packing_table, law_table)
    packing_table = validate_section("packing", _raw_table(raw, "packing"), sections["packing"], profiles)
    config = {}
    for name, fields in sections.items():
        done = {"packing": packing_table, "law": law_table}
        config[name] = done[name] if name in done else validate_section(name, _raw_table(raw, name), fields, profiles)
    config["loading"]["ranges"] = _validate_ranges(config["loading"]["ranges"])
    contact_law.validate_law(config)
    packing_section.validate_packing(config)
    case_limits.check_ranges_against_probe(config)
    case_limits.check_overlaps(config)
    return config


def upgrade_case(case: dict[str, Any], schema_version: int) -> dict[str, Any]:
    """A validated case recorded by a sidecar of ``schema_version``, in today's layout (for :func:`validate_config`).

    Version 1 (sidecars without a version) kept the assemblies' damping in ``packing.damping`` and their servo
    damping in a module constant (0.25), with ``numerics.damping`` and ``numerics.servo_stress_damping`` unused,
    and allowed any outputs folder (a recorded run's folder is where its files are, not where it may write).
    Versions 1 and 2 measured every level's K0 by probes: ``loading.modulus = "probes"``.
    """
    case = copy.deepcopy(case)
    if schema_version < 2:
        outputs = case.get("outputs", {})
        if results_directory_error(outputs.get("directory", "results")):
            outputs["directory"] = "results"  # version 1 wrote anywhere (the FEM reference: reference/fem_package)
        packing_table = case.get("packing", {})
        damping = packing_table.pop("damping", None)
        if packing_table.get("kind", "single_grain") != "single_grain":
            numerics = case.setdefault("numerics", {})
            if damping is not None:
                numerics["damping"] = damping
            numerics["servo_stress_damping"] = 0.25
    if schema_version < 3:
        case.setdefault("loading", {})["modulus"] = "probes"
    return case


def applicable_part(case: Mapping[str, Any]) -> dict[str, Any]:
    """A resolved case without the fields that do not apply to it (validation fills every field, but a case that
    sets a field of another packing category or an unused law parameter is an error): what re-validates."""
    category = packing_kind(case["packing"]["kind"]).category
    law_table = case.get("law", {})
    used = contact_law.law_parameter_names(law_table.get("base", "hertz"), law_table.get("roughness", "none"))
    kept: dict[str, Any] = {}
    for section, values in case.items():
        fields = schema().get(section, {})
        kept[section] = {key: value for key, value in values.items()
                         if not (key in fields and fields[key].applies_to and category not in fields[key].applies_to)}
        if section == "law":
            kept[section] = {key: value for key, value in kept[section].items()
                             if not (key in contact_law.PARAMETER_FIELDS and key not in used)
                             and not (key in LATERAL_EXTENSION_KEYS and not law_table.get("lateral_extension"))}
    return kept


def run_from_sidecar(sidecar: Mapping[str, Any]) -> Run:
    """Rebuild the validated :class:`Run` a sidecar records (older sidecars: :func:`upgrade_case`)."""
    case = applicable_part(upgrade_case(sidecar["case"], int(sidecar.get("schema_version", 1))))
    return Run(run_id=sidecar["run_id"], case_name=sidecar.get("case_name", sidecar["run_id"]),
               config=validate_config(case), source=sidecar.get("case_file", ""))


def _validate_ranges(ranges: list[Any]) -> list[dict[str, Any]]:
    if not ranges:
        raise CaseError("loading.ranges", "must hold at least one stress range")
    checked = []
    for index, entry in enumerate(ranges):
        path = f"loading.ranges[{index}]"
        stress_range = validate_section(path, entry, RANGE_FIELDS)
        if not stress_range["sigma_min_pa"] < stress_range["sigma_max_pa"]:
            raise CaseError(f"{path}.sigma_max_pa", f"must exceed sigma_min_pa ({stress_range['sigma_min_pa']:g} Pa), "
                                                    f"got {stress_range['sigma_max_pa']:g} Pa")
        checked.append(stress_range)
    return checked


def _field_spec(path: str) -> Field:
    section, _, key = path.partition(".")
    sections = schema()
    if section not in sections or key not in sections[section]:
        raise CaseError(f"sweep.{path}", "names no case field (use 'section.key', e.g. 'material.poisson_ratio')")
    if path in UNSWEEPABLE:
        raise CaseError(f"sweep.{path}", "cannot be swept (it names files, selects the executable or holds tables): "
                                         "write one case file per value")
    return sections[section][key]


def _category_of(raw: Mapping[str, Any]) -> str:
    table = raw.get("packing", {})
    kind = table.get("kind", "single_grain") if isinstance(table, dict) else "single_grain"
    return packing_kind(validate_value("packing.kind", kind, packing_section.packing_fields()["kind"])).category


def apply_preset(raw: dict[str, Any]) -> dict[str, Any]:
    """The case with its preset's values for its packing category filled in wherever the case says nothing.

    The preset's values are checked here, so that an error in a preset names the preset."""
    case_table = raw.get("case", {})
    name = case_table.get("preset", "") if isinstance(case_table, dict) else ""
    if not name:
        return raw
    validate_value("case.preset", name, CASE_FIELDS["preset"])
    tables = case_reading.read_preset(name, _category_of(raw))
    sections = schema()
    merged = copy.deepcopy(raw)
    for section, values in tables.items():
        if section not in ("numerics", "loading", "packing"):
            raise CaseError("case.preset", f"preset {name!r} sets [{section}]; presets set numerics, loading, packing")
        for key, value in values.items():
            if key not in sections[section] or key == "ranges":
                raise CaseError("case.preset", f"preset {name!r}: {section}.{key} is no numerics field")
            validate_value(f"case.preset ({name}: {section}.{key})", value, sections[section][key])
        own = merged.get(section, {})
        if not isinstance(own, dict):
            raise CaseError(section, f"must be a table, got {type(own).__name__}")
        merged[section] = {**values, **own}
    return merged


def _sweep_axes(sweep: Any) -> list[list[tuple[str, Any]]]:
    """The validated values of each swept field: no duplicates, at most case_limits.MAX_RUNS combinations."""
    if not isinstance(sweep, dict):
        raise CaseError("sweep", "must be a table of 'section.key' = [values]")
    axes = []
    for path, values in sweep.items():
        spec = _field_spec(path)
        if not isinstance(values, list) or not values:
            raise CaseError(f"sweep.{path}", "must be a non-empty list of values")
        case_limits.check_run_count([len(axis) for axis in axes] + [len(values)])
        checked = [validate_value(f"sweep.{path}", value, spec) for value in values]
        for index, value in enumerate(checked):
            if value in checked[:index]:
                raise CaseError(f"sweep.{path}", f"lists {value!r} more than once")
        axes.append([(path, value) for value in checked])
    return axes


def expand_sweep(raw: dict[str, Any], source: str = "<memory>") -> list[Run]:
    """Validate a parsed case and expand its ``[sweep]`` into runs (Cartesian product, file order)."""
    raw = apply_preset(raw)
    axes = _sweep_axes(raw.get("sweep", {}))
    base = {key: value for key, value in raw.items() if key != "sweep"}
    runs = []
    for combination in itertools.product(*axes) if axes else [()]:
        variant = copy.deepcopy(base)
        for path, value in combination:
            section, _, key = path.partition(".")
            if not isinstance(variant.setdefault(section, {}), dict):
                raise CaseError(section, f"must be a table, got {type(variant[section]).__name__}")
            variant[section][key] = value
        config = validate_config(variant)
        name = config["case"]["name"]
        runs.append(Run(run_id=run_ids.run_id(name, combination), case_name=name, config=config, source=source))
    run_ids.check_distinct((run.run_id, _combination_text(run, axes)) for run in runs)
    return runs


def _combination_text(run: Run, axes: list[list[tuple[str, Any]]]) -> str:
    section_values = [(path, run.config[path.partition('.')[0]][path.partition('.')[2]]) for path, _ in
                      (axis[0] for axis in axes)]
    return ", ".join(f"{path} = {value!r}" for path, value in section_values) or run.case_name


def load_case(path: str | Path) -> list[Run]:
    """Read, validate and expand a case file. Raises :class:`CaseError` naming the field."""
    path = Path(path)
    return expand_sweep(case_reading.read_toml(path), source=str(path))


def check_study(study: Mapping[str, list[Run]]) -> None:
    """The runs of one study ({case file: runs}) write distinct files: a results folder and run id used by two
    runs is an error naming both case files (the second would overwrite the first)."""
    run_ids.check_distinct((f"{run.outputs.directory}/{run.case_name}/{run.run_id}", source)
                           for source, runs in study.items() for run in runs)


def log_spaced_levels(sigma_min_pa: float, sigma_max_pa: float, n_levels: int) -> list[float]:
    """``n_levels`` stresses [Pa] log-spaced from ``sigma_min_pa`` to ``sigma_max_pa``, endpoints included."""
    ratio = math.log(sigma_max_pa / sigma_min_pa)
    return [sigma_min_pa * math.exp(ratio * index / (n_levels - 1)) for index in range(n_levels)]


def stress_levels(stress_range: Mapping[str, Any] | StressRange) -> list[float]:
    """Log-spaced levels [Pa] of one validated range (a :class:`StressRange` or its table), endpoints included."""
    if isinstance(stress_range, StressRange):
        return stress_range.levels_pa()
    return log_spaced_levels(stress_range["sigma_min_pa"], stress_range["sigma_max_pa"], stress_range["n_levels"])


def main() -> None:
    parser = argparse.ArgumentParser(description="Validate case files (one study), or print the case schema.")
    parser.add_argument("cases", nargs="*", help="case files to validate")
    parser.add_argument("--schema", action="store_true", help="print every field as a markdown table")
    parser.add_argument("--executable", action="store_true",
                        help="print the YADE executable each case asks for (numerics.precision), one per file")
    args = parser.parse_args()
    if args.schema:
        print(schema_document())
    study, failed = {}, False
    for case_path in args.cases:
        try:
            study[case_path] = load_case(case_path)
        except CaseError as error:
            print(f"{case_path}: error: {error}", file=sys.stderr)
            failed = True
    try:
        check_study(study)
    except CaseError as error:
        print(f"error: {error}", file=sys.stderr)
        failed = True
    if failed:
        sys.exit(2)  # 2: invalid input (1 is a simulation that failed)
    if args.executable:
        for runs in study.values():
            print(YADE_EXECUTABLES[runs[0].numerics.precision])
        return
    for case_path, runs in study.items():
        print("\n".join(describe_case(case_path, runs)))
    if len(study) > 1:
        total = cost_estimate.study_seconds([run for runs in study.values() for run in runs])
        print(f"study: {sum(len(runs) for runs in study.values())} runs, {cost_estimate.summary(total)}")


if __name__ == "__main__":
    main()
