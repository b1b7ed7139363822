#!/usr/bin/env bash
# Run the study: every case given (default: cases/*.toml), then write report/.
#   ./run_all.sh                      the default study
#   ./run_all.sh cases/x.toml ...     only these cases (report still covers all of results/)
# Installs what a fresh Debian 12 machine lacks when run as root; otherwise prints the apt-get line.
set -euo pipefail
cd "$(dirname "$0")"
PYTHON=/usr/bin/python3

tools/install_debian_packages.sh

if [ $# -gt 0 ]; then cases=("$@"); else cases=(cases/*.toml); fi

# Validate every case before any simulation starts.
"$PYTHON" -m analysis.cases "${cases[@]}"

total=${#cases[@]}
index=0
for case_file in "${cases[@]}"; do
  index=$((index + 1))
  executable=$("$PYTHON" -m analysis.cases --executable "$case_file")
  echo "== case $index/$total: $case_file ($executable)"
  "$executable" -n -x yade_scripts/run_case.py "$case_file" --progress "case $index/$total" \
    2> >(grep -v -e '^TCP python prompt' -e '^XMLRPC info provider' -e '^Welcome to Yade' -e '^Using python version' -e '^Running script' >&2) \
    | grep -v -e '^TCP python prompt' -e '^XMLRPC info provider' -e '^Welcome to Yade' -e '^Using python version' -e '^Running script'
done

# Analytic uniaxial curves (F and U(R) against strain) for the report's Figure 6.3 analogue.
"$PYTHON" -m analysis.uniaxial_runs >/dev/null
"$PYTHON" -m analysis.report
