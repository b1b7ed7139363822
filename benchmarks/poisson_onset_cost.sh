#!/bin/sh
# Cost of the Poisson-corrected law at the Hertz runs' damping against Hertz itself (issue: <= 1.4x), paired runs.
#
#   sh benchmarks/poisson_onset_cost.sh [RUNS]
#
# A: cases/smoke/packing_random_poisson_smoke.toml (N = 100, nu = 0.49, damping 0.2, 12 levels to 200 MPa, phased
# onset, light-contact ratio 0.2). B: the same case under Hertz (its law table replaced; everything else equal).
# Every run writes into a fresh directory under $TMPDIR (a rerun must not resume). farm-bench alternates A B A B
# and gives the ratio pair by pair; quote its medians. Results: benchmarks/results/packing_performance_notes.md.
set -eu
runs=${1:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
smoke=cases/smoke/packing_random_poisson_smoke.toml
hertz=$work/packing_random_hertz_smoke.toml
sed -e 's/^name = "packing_random_poisson_smoke"/name = "packing_random_hertz_smoke"/' \
    -e 's/^base = "tatara"/base = "hertz"/' -e '/^lateral_extension/d' -e '/^light_contact_ratio/d' "$smoke" > "$hertz"
farm-bench -n "$runs" --warmup 0 --timeout 1800 \
    --vs "sh -c 'rm -rf $work/b; exec yade -n -x yade_scripts/run_case.py $hertz --results-dir $work/b'" \
    -- sh -c "rm -rf $work/a; exec yade -n -x yade_scripts/run_case.py $smoke --results-dir $work/a"
