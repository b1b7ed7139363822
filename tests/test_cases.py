"""Case validation: every malformed case gets an error naming its field, before anything runs."""
from pathlib import Path

import pytest

from analysis.cases import CaseError, expand_sweep, load_case, stress_levels
from analysis.schema import REQUIRED

BAD_CASES = sorted((Path(__file__).parent / "bad_cases").glob("*.toml"))
CASES = sorted(p for p in (Path(__file__).parents[1] / "cases").rglob("*.toml") if p.parent.name != "presets")


def expected_field(path: Path) -> str:
    first = path.read_text().splitlines()[0]
    assert first.startswith("# expect: ")
    return first.removeprefix("# expect: ")


def test_corpus_is_large():
    assert len(BAD_CASES) >= 15


@pytest.mark.parametrize("path", BAD_CASES, ids=lambda p: p.stem)
def test_bad_case_names_its_field(path):
    with pytest.raises(CaseError) as error:
        load_case(path)
    assert error.value.field == expected_field(path), str(error.value)
    assert str(error.value).startswith(expected_field(path))


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_shipped_cases_are_valid(path):
    assert load_case(path)


def test_poisson_error_states_the_allowed_range():
    with pytest.raises(CaseError, match=r"\[0.0, 0.5\)"):
        expand_sweep({"case": {"name": "x"}, "material": {"poisson_ratio": 0.5}})


def test_defaults_are_filled_and_sweep_expands_in_order():
    runs = expand_sweep({"case": {"name": "x"}, "sweep": {"material.poisson_ratio": [0.01, 0.49]}})
    assert [run.config["material"]["poisson_ratio"] for run in runs] == [0.01, 0.49]
    assert runs[0].run_id != runs[1].run_id
    assert runs[0].config["material"]["shear_modulus_pa"] == 29.0e9
    # E = 2G(1 + nu): 69.6 GPa at nu = 0.2 (the paper's stated value)
    assert abs(expand_sweep({"case": {"name": "x"}})[0].young_modulus_pa - 69.6e9) < 1.0


def test_every_field_has_description_unit_and_default():
    from analysis.cases import schema

    for section, fields in schema().items():
        for key, field in fields.items():
            assert field.description and field.unit, f"{section}.{key}"
            assert field.default is not None or field.default is REQUIRED, f"{section}.{key}"


def test_levels_are_log_spaced_with_endpoints():
    levels = stress_levels({"sigma_min_pa": 1e5, "sigma_max_pa": 1e8, "n_levels": 31})
    assert len(levels) == 31 and abs(levels[0] - 1e5) < 1e-9 and abs(levels[-1] / 1e8 - 1) < 1e-14
    assert abs(levels[10] / 1e6 - 1) < 1e-12


def test_schema_document_is_current():
    from analysis.cases import schema_document

    document = (Path(__file__).parents[1] / "docs" / "case_schema.md").read_text()
    assert document.strip() == schema_document().strip(), "regenerate: python3 -m analysis.cases --schema > docs/case_schema.md"


def test_preset_fills_defaults_and_the_case_overrides():
    runs = expand_sweep({"case": {"name": "x", "preset": "fast"}, "numerics": {"check_interval": 3}})
    numerics = runs[0].config["numerics"]
    assert numerics["residual_tolerance"] == 1e-5 and numerics["check_interval"] == 3
    assert runs[0].config["loading"]["probe_relative_size"] == 1e-2
    with pytest.raises(CaseError) as error:
        expand_sweep({"case": {"name": "x", "preset": "turbo"}})
    assert error.value.field == "case.preset"


@pytest.mark.parametrize("preset", ["fast", "default", "reference"])
def test_presets_are_valid(preset):
    assert expand_sweep({"case": {"name": "x", "preset": preset}})
