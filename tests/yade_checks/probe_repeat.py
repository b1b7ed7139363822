"""YADE check: a level whose packing rearranges inside its probes is probed again.

    yade -n -x tests/yade_checks/probe_repeat.py OUT.json

``loading.equilibrate`` is replaced by an elastic box with K0 = K_c sigma'^n (so the true K0 of the probe is
known in closed form) in which the first ``collapses`` upper probes also lose extra volume, as a packing does
when a force chain buckles. Records what ``loading.probe_level`` returns for three cases.
"""
import json
import sys
from pathlib import Path
from types import SimpleNamespace

sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[2]))  # YADE's execfile: the repo without PYTHONPATH

from yade_scripts import loading, recording  # noqa: E402
from yade_scripts.launcher import run_main  # noqa: E402

DELTA = 1e-2
EXPONENT = 0.4
K_C = 2.0e5  # Pa^(1-n): K0 = K_C sigma'^n
TARGET_PA = 1e6
COLLAPSE_STRAIN = 2e-4  # extra volumetric strain of a rearrangement (the probe's elastic one is ~2.6e-5)
STEPS = 100


def elastic_strain(stress_pa: float) -> float:
    """eps_v = integral d sigma / K(sigma) = sigma^(1-n) / (K_C (1-n))."""
    return stress_pa ** (1.0 - EXPONENT) / (K_C * (1.0 - EXPONENT))


def true_modulus() -> float:
    low, high = TARGET_PA * (1 - DELTA), TARGET_PA * (1 + DELTA)
    return (high - low) / (elastic_strain(high) - elastic_strain(low))


def fake_equilibrate(collapses: int):
    history = {"upper_probes": 0, "extra_strain": 0.0}

    def equilibrate(scene, target_pa, tolerance=None, unbalanced_tolerance=None):
        if target_pa > TARGET_PA * (1 + DELTA / 2):
            history["upper_probes"] += 1
            if history["upper_probes"] <= collapses:
                history["extra_strain"] += COLLAPSE_STRAIN
        side = (1e-6 * 2.718281828459045 ** -(elastic_strain(target_pa) + history["extra_strain"])) ** (1 / 3)
        state = recording.BoxState((side,) * 3, (target_pa * side * side,) * 6, (target_pa,) * 6)
        return loading.Equilibrium(target_pa, state, STEPS, 1e-6, 1e-6, 0.0, 1e-6)

    return equilibrate


def probe(collapses: int, tolerance: float) -> dict:
    loading.equilibrate = fake_equilibrate(collapses)
    recording.state_problem = lambda scene, state: None  # the fake box holds no grains to check
    scene = SimpleNamespace(equilibrium=SimpleNamespace(probe_repeat_tolerance=tolerance), periodic=False,
                            run=SimpleNamespace(loading=SimpleNamespace(probe_relative_size=DELTA),
                                                numerics=SimpleNamespace(level_approach="servo")))
    result = loading.probe_level(scene, TARGET_PA)
    return {"bulk_modulus_pa": result.probe_bulk_modulus_pa, "repeats": result.repeats, "steps": result.steps,
            "mismatch": result.half_modulus_mismatch, "elastic": result.is_elastic(tolerance, DELTA)}


def main(argv: list[str]) -> int:
    Path(argv[0]).write_text(json.dumps({
        "true_modulus_pa": true_modulus(), "max_repeats": loading.MAX_PROBE_REPEATS,
        "one_collapse": probe(1, 0.1), "no_check": probe(1, 0.0), "keeps_collapsing": probe(10, 0.1),
        "elastic": probe(0, 0.1)}))
    return 0


if __name__ == "__main__":
    run_main(main, sys.argv[1:])
