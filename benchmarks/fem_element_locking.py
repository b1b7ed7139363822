"""The element candidate (docs/fem.md, "Candidate: the element"): does the paper's C3D20R, or the package's P2
tetrahedron, lock at nu = 0.49? fem.locking_check's plane-strain Lame cylinder for three elements, nu = 0.3, 0.49,
0.499, two structured meshes.

    /usr/bin/python3 -m benchmarks.fem_element_locking  -> benchmarks/results/fem_element_locking.csv  (~1 min)
"""
from __future__ import annotations

import sys
from pathlib import Path

from analysis.records import write_rows_atomic
from fem.locking_check import locking_table

RESULTS = Path(__file__).resolve().parent / "results"


def main() -> int:
    rows = locking_table()
    write_rows_atomic(RESULTS / "fem_element_locking.csv", rows, list(rows[0]))
    print("| element | cells | DOFs | nu = 0.3 | nu = 0.49 | nu = 0.499 |")
    print("|---|---|---|---|---|---|")
    keys = dict.fromkeys((r["radial_cells"], r["element"]) for r in rows)  # table order, once each
    for radial_cells, element in keys:
        part = [r for r in rows if r["element"] == element and r["radial_cells"] == radial_cells]
        print(f"| {part[0]['label']} | {radial_cells} x {part[0]['angular_cells']} | {part[0]['dofs']} | "
              + " | ".join(f"{r['displacement_ratio']:.5f}" for r in part) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
