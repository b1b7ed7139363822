"""The pairing rule (analysis.pairing): runs sharing a pairing key must be one experiment, or the report stops with
one line naming both runs and the field they differ in."""
import json
import subprocess
import sys
from pathlib import Path

import pandas
import pytest

from analysis import pairing
from analysis.cases import expand_sweep, load_case

ROOT = Path(__file__).resolve().parents[1]


def packing_run(name: str, **material):
    """(table, sidecar) of a random N = 300 packing's run of case ``name`` (the table only as the checker reads it)."""
    (run,) = expand_sweep({"case": {"name": name}, "material": {"poisson_ratio": 0.2, **material},
                           "packing": {"kind": "random", "n_grains": 300, "seed": 1},
                           "loading": {"ranges": [{"sigma_min_pa": 1e5, "sigma_max_pa": 1e8, "n_levels": 7}]}})
    table = pandas.DataFrame({"packing": [run.packing_label], "law": ["hertz"], "poisson_ratio": [0.2]})
    return table, {"kind": "dem", "run_id": run.run_id, "case": run.config}


def test_the_same_run_in_two_case_files_is_one_experiment():
    pairing.check_unambiguous(pairing.assembly_entries([packing_run("a"), packing_run("b")]))


def test_another_stress_range_is_another_key():
    first, second = packing_run("a"), packing_run("b")
    second[1]["case"]["loading"]["ranges"] = [{"sigma_min_pa": 1e5, "sigma_max_pa": 1e7, "n_levels": 5}]
    pairing.check_unambiguous(pairing.assembly_entries([first, second]))


def test_two_experiments_under_one_key_are_refused_naming_both_and_the_field():
    with pytest.raises(pairing.AmbiguousPairing) as error:
        pairing.check_unambiguous(pairing.assembly_entries([packing_run("a"), packing_run("b", shear_modulus_pa=30e9)]))
    message = str(error.value)
    assert "runs a and b" in message and "material.shear_modulus_pa: 29000000000.0 against 30000000000.0" in message
    assert "random_mono_N300" in message and "seed 1" in message


def test_the_report_stops_with_one_line(tmp_path):
    """The report's command line: exit status 2 and one 'error:' line, no traceback, no report written."""
    results = tmp_path / "results"
    for name, material in (("a", {}), ("b", {"shear_modulus_pa": 30e9})):
        table, sidecar = packing_run(name, **material)
        folder = results / name
        folder.mkdir(parents=True)
        full = pandas.DataFrame({"run_id": sidecar["run_id"], "packing": table.packing.iloc[0], "law": "hertz",
                                 "poisson_ratio": 0.2, "range_index": 0, "level_index": range(3),
                                 "sigma_target_pa": [1e5, 1e6, 1e7], "effective_stress_pa": [1e5, 1e6, 1e7],
                                 "bulk_modulus_pa": [1e8, 2e8, 4e8]})
        full.to_csv(folder / f"{sidecar['run_id']}.csv", index=False)
        (folder / f"{sidecar['run_id']}.json").write_text(json.dumps({**sidecar, "case_name": name}))
    report_dir = tmp_path / "report"
    completed = subprocess.run([sys.executable, "-m", "analysis.report", "--results", str(results), "--report",
                                str(report_dir)], cwd=ROOT, capture_output=True, text=True)
    assert completed.returncode == 2
    lines = [line for line in completed.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: runs a and b") and "Traceback" not in completed.stderr
    assert not (report_dir / "README.md").exists()


@pytest.mark.parametrize("pattern", ["cases/*.toml", "cases/large/*.toml", "cases/poisson/*.toml"])
def test_shipped_cases_hold_no_ambiguous_pairing(pattern):
    """Every assembly run of a target's case files, keyed as the report keys them: no two are different
    experiments under one key (the path-scatter case first differed from the seed-spread one in its step cap)."""
    results = []
    for path in sorted(ROOT.glob(pattern)):
        for run in load_case(path):
            table = pandas.DataFrame({"packing": [run.packing_label], "law": [run.contact_law().label],
                                      "poisson_ratio": [run.config["material"]["poisson_ratio"]]})
            results.append((table, {"kind": "dem", "run_id": f"{path.name}:{run.run_id}", "case": run.config}))
    pairing.check_unambiguous(pairing.assembly_entries(results))
