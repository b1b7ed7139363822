#!/bin/sh
# Cost of the Poisson-corrected law at the Hertz runs' damping against Hertz itself (issue: <= 1.4x), paired runs.
#
#   sh benchmarks/poisson_onset_cost.sh [RUNS [LIGHT_CONTACT_PERIOD [CHECK_INTERVAL]]]
#
# A: cases/smoke/packing_random_poisson_smoke.toml (N = 100, nu = 0.49, damping 0.2, 12 levels to 200 MPa, phased
# onset, light-contact ratio 0.2). B: the same case under Hertz (its law table replaced; everything else equal).
# LIGHT_CONTACT_PERIOD and CHECK_INTERVAL, when given, set numerics.light_contact_period and numerics.check_interval
# in A only (B stays the Hertz twin as it is); without them A is the smoke case unchanged.
# Every run writes into a fresh directory under $TMPDIR (a rerun must not resume); with POISSON_COST_KEEP=DIR the
# runs' results are kept in DIR/a.<pid> and DIR/b.<pid> (to see whether every level settled). benchmarks/paired_cpu_time.py alternates
# A B A B and gives the ratio pair by pair; quote its medians. Results: benchmarks/results/packing_performance_notes.md.
set -eu
runs=${1:-3}
period=${2:-}
interval=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
keep=${POISSON_COST_KEEP:-$work}
mkdir -p "$keep"
smoke=cases/smoke/packing_random_poisson_smoke.toml
hertz=$work/packing_random_hertz_smoke.toml
sed -e 's/^name = "packing_random_poisson_smoke"/name = "packing_random_hertz_smoke"/' \
    -e 's/^base = "tatara"/base = "hertz"/' -e '/^lateral_extension/d' -e '/^light_contact_ratio/d' "$smoke" > "$hertz"
poisson=$smoke
if [ -n "$period$interval" ]; then
    poisson=$work/packing_random_poisson_smoke.toml
    cp "$smoke" "$poisson"
    [ -z "$period" ] || sed -i "s/^\[numerics\]\$/[numerics]\nlight_contact_period = $period/" "$poisson"
    [ -z "$interval" ] || sed -i -e '/^check_interval/d' -e "s/^\[numerics\]\$/[numerics]\ncheck_interval = $interval/" \
        "$poisson"
fi
/usr/bin/python3 -m benchmarks.paired_cpu_time -n "$runs" --timeout 1800 \
    --vs "sh -c 'exec yade -n -x yade_scripts/run_case.py $hertz --results-dir $keep/b.\$\$'" \
    -- sh -c "exec yade -n -x yade_scripts/run_case.py $poisson --results-dir $keep/a.\$\$"
