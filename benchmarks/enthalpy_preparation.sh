#!/bin/sh
# Cost of a frictionless Hertz packing's curve with its states found by enthalpy minimisation (packing.compaction and
# numerics.level_approach = "enthalpy_minimisation") against radius growth and the servo or cell controller (the
# default), paired runs. Issue "Bulk, not walls": N = 1000 prepared at 100 kPa in <= 2 min on one core.
#
#   sh benchmarks/enthalpy_preparation.sh [BOUNDARY [N [RUNS]]]      (walls | periodic; default periodic 1000 1)
#
# A: cases/large/packing_wall_effect.toml's packing (random mono Hertz, G = 29 GPa, nu = 0.2, seed 1, 0.1-10 MPa,
# 5 levels) with both minimisation settings, as shipped; B: the same case with the defaults (growth, then the servo or
# the cell's controller). One thread
# each; benchmarks/paired_cpu_time.py alternates A B and gives the ratio pair by pair. Results: benchmarks/results/enthalpy_preparation_notes.md.
set -eu
boundary=${1:-periodic}
grains=${2:-1000}
runs=${3:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
base=cases/large/packing_wall_effect.toml
sed -e '/^\[sweep\]/,$d' -e "s/^n_grains = .*/n_grains = $grains/" -e "s/^boundary = .*/boundary = \"$boundary\"/" \
    -e '/^compaction = /d' -e '/^level_approach = /d' \
    -e 's/^name = .*/name = "growth_servo"/' "$base" > "$work/growth_servo.toml"
sed -e 's/^name = .*/name = "enthalpy_minimisation"/' \
    -e 's/^\[packing\]/[packing]\ncompaction = "enthalpy_minimisation"/' \
    -e 's/^\[numerics\]/[numerics]\nlevel_approach = "enthalpy_minimisation"/' "$work/growth_servo.toml" \
    > "$work/enthalpy_minimisation.toml"
export OMP_NUM_THREADS=1
/usr/bin/python3 -m benchmarks.paired_cpu_time -n "$runs" --timeout 3600 \
    --vs "sh -c 'rm -rf $work/b; exec yade -n -x yade_scripts/run_case.py $work/growth_servo.toml --results-dir $work/b'" \
    -- sh -c "rm -rf $work/a; exec yade -n -x yade_scripts/run_case.py $work/enthalpy_minimisation.toml --results-dir $work/a"
